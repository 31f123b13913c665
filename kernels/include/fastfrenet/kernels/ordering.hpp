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
  std::vector<std::uint64_t> candidates;  ///< order_first / order_more: the keys of the selection's top bucket
};

/// Writes every non-padding slot of `batch` to `order`: feasible before infeasible, then by total cost (NaN costs
/// last), ties by slot index. The order is exact in double: a radix sort on a float key, then runs of equal float
/// keys re-sorted by the full cost. With an executor the radix passes run in parallel; the result is identical.
void order_trajectories(const soa::TrajectoryBatch& batch, std::vector<std::uint32_t>& order,
                        const Executor* executor = nullptr, OrderingWorkspace* workspace = nullptr);

/// order_trajectories' order, lazily (for a search that reads only its beginning): writes every non-padding slot
/// to `order`, of which the first `sorted` (the return value, at least min(k, trajectories)) are those of the full
/// order and the rest in no particular order. O(n + sorted log sorted) instead of the full sort's passes over n.
/// The prefix ends after a whole run of equal float keys, so its exact re-sort gives the full order's entries.
std::size_t order_first(const soa::TrajectoryBatch& batch, std::vector<std::uint32_t>& order, std::size_t k,
                        const Executor* executor = nullptr, OrderingWorkspace* workspace = nullptr);

/// Extends the sorted prefix of an order_first order by at least min(k, the rest) entries; `workspace` must be the
/// one of that order_first call (it keeps the keys), with the batch unchanged since. Returns the new prefix length.
std::size_t order_more(const soa::TrajectoryBatch& batch, std::vector<std::uint32_t>& order, std::size_t sorted,
                       std::size_t k, OrderingWorkspace& workspace);

/// The first min(k, trajectories) entries of that same order, by partial selection (O(n + k log k)).
void select_best(const soa::TrajectoryBatch& batch, std::size_t k, std::vector<std::uint32_t>& best);

}  // namespace fastfrenet::kernels
