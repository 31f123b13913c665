#pragma once
/// \file
/// Ordering for the lazy collision stage: feasible trajectories first, then ascending total cost, ties by slot.
/// Only slot indices move; the trajectory data stays where it is.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fastfrenet/kernels/executor.hpp"
#include "fastfrenet/soa/aligned_column.hpp"
#include "fastfrenet/soa/trajectory_batch.hpp"

namespace fastfrenet::kernels {

/// Scratch memory of the ordering, kept by the caller across planning cycles (no allocation once warm).
struct OrderingWorkspace {
  soa::Column<std::uint64_t> keys, scratch;
  std::vector<std::uint32_t> first_key, counts, offsets;
};

/// Writes every non-padding slot of `batch` to `order`: feasible before infeasible, then by total cost (NaN costs
/// last), ties by slot index. The order is exact in double: a radix sort on a float key, then runs of equal float
/// keys re-sorted by the full cost. With an executor the radix passes run in parallel; the result is identical.
void order_trajectories(const soa::TrajectoryBatch& batch, std::vector<std::uint32_t>& order,
                        const Executor* executor = nullptr, OrderingWorkspace* workspace = nullptr);

/// The first min(k, trajectories) entries of that same order, by partial selection (O(n + k log k)).
void select_best(const soa::TrajectoryBatch& batch, std::size_t k, std::vector<std::uint32_t>& best);

}  // namespace fastfrenet::kernels
