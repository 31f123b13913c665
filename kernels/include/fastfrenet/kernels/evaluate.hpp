#pragma once
/// \file
/// The fused evaluation of a trajectory batch: Frenet polynomials -> Cartesian states -> feasibility -> costs.

#include <cstdint>
#include <span>
#include <string_view>

#include "fastfrenet/kernels/executor.hpp"
#include "fastfrenet/kernels/types.hpp"
#include "fastfrenet/soa/point_states.hpp"
#include "fastfrenet/soa/trajectory_batch.hpp"

namespace fastfrenet::kernels {

/// True when this CPU can run `isa` (and the library was built with it).
bool isa_supported(Isa isa) noexcept;
/// The widest supported ISA; the environment variable FASTFRENET_ISA=scalar|avx2|avx512 narrows it.
Isa best_isa() noexcept;
std::string_view isa_name(Isa isa) noexcept;
std::string_view precision_name(Precision p) noexcept;
/// Lanes per vector of `backend`'s CPU kernels (1 scalar, 8 AVX2 float, 4 AVX2 double, 16 / 8 AVX-512): the unit in
/// which ObstacleStage runs a batch. Throws InvalidInput when its ISA is not supported here.
std::size_t backend_lane_width(Backend backend);

/// Checks settings and path (finite values, dt > 0, 2 <= points <= kMaxPoints, non-negative limits and weights,
/// a path with at least one segment) and throws InvalidInput naming the first problem.
void validate(const ReferencePathView& path, const EvaluationSettings& settings);
/// The batch checks of evaluate (non-empty, initial state on the path, finite group parameters, slots in range),
/// for every backend (the CUDA one included). Throws InvalidInput naming the group and the problem.
void validate_batch(const soa::TrajectoryBatch& batch, const ReferencePathView& path, const EvaluationSettings& settings);

/// Evaluates every group of `batch`: for each trajectory (slot) writes the first violating point of each check,
/// the feasibility flag, the kernel's cost terms and the total cost (the weighted sum of the kernel's terms; the
/// obstacle stage, evaluate_obstacle_costs, adds its own). Per-point states are not kept (evaluate_states).
///
/// The math is one lane-generic implementation (kernels/pipeline.hpp); `backend` picks the scalar reference or a
/// SIMD instantiation, `executor` (optional) spreads groups over its threads. Results do not depend on the thread
/// count. Throws InvalidInput for bad settings, an unsupported ISA, or a batch whose parameters are not finite.
void evaluate(soa::TrajectoryBatch& batch, const ReferencePathView& path, const EvaluationSettings& settings,
              Backend backend, const Executor* executor = nullptr);

/// Re-runs the same fused kernel for the vectors of lanes that hold `slots` and keeps their per-point states in
/// `out` (row k = slots[k]). The batch's results are not touched (obstacle terms added to total_cost stay).
/// `only` (optional) names the quantities to keep; the others stay 0 (the collision checks need x, y, heading).
void evaluate_states(soa::TrajectoryBatch& batch, std::span<const std::uint32_t> slots,
                     const ReferencePathView& path, const EvaluationSettings& settings, Backend backend,
                     soa::PointStates& out, std::span<const soa::PointQuantity> only = {});

}  // namespace fastfrenet::kernels
