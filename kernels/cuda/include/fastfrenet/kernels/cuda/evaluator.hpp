#pragma once
/// \file
/// The CUDA backend of the fused kernel: the same lane-generic math as the CPU backends (kernels/pipeline.hpp,
/// compiled by nvcc with `float` lanes, one GPU thread per trajectory, one block per group), plus the ordering on
/// the device (feasible trajectories by total cost; only the best k and their costs come back).
///
/// This header needs no CUDA headers: the planner and the benchmark include it and link fastfrenet::cuda, which
/// exists when the build found the CUDA toolkit (FASTFRENET_HAVE_CUDA). Without a device at run time, available()
/// is false and constructing an Evaluator throws InvalidInput: callers fall back to the CPU backends.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fastfrenet/kernels/obstacles.hpp"
#include "fastfrenet/kernels/types.hpp"
#include "fastfrenet/soa/trajectory_batch.hpp"

namespace fastfrenet::kernels::cuda {

/// True when a CUDA device can be used (driver and at least one device); never throws.
bool available() noexcept;
/// "NVIDIA H100 80GB HBM3 (sm_90, 132 SMs)" or why none is usable.
std::string device_description();

/// Times of one call (milliseconds): upload (host staging + copy to the device), the fused kernel alone, the device
/// ordering, the download of the results, and the whole call as the host sees it (end to end).
struct Timing {
  double upload_ms = 0, kernel_ms = 0, order_ms = 0, download_ms = 0, total_ms = 0;
};

/// What comes back from the device.
struct Results {
  std::vector<std::uint32_t> top;  ///< the best feasible slots by total cost (ties by slot), at most k
  std::vector<double> top_cost;    ///< their total costs
  std::size_t feasible = 0;        ///< feasible trajectories in the whole batch
  Timing timing;
};

/// Owns the device memory, the stream and the pinned host buffers, reused across planning cycles: a call
/// allocates only when the batch or the path is larger than every earlier one.
class Evaluator {
 public:
  struct Options {
    int device = 0;
    /// Capture the cycle (upload, kernel, ordering, download) as a CUDA graph and replay it while the batch's shape
    /// stays the same: small batches are not dominated by launch overhead.
    bool use_graphs = true;
  };
  Evaluator();
  explicit Evaluator(Options options);
  ~Evaluator();
  Evaluator(const Evaluator&) = delete;
  Evaluator& operator=(const Evaluator&) = delete;

  /// Evaluates every trajectory of `batch` (its coefficients as fill_batch wrote them) on the device, with
  /// `obstacles` (prepared, on the time grid) also the obstacle cost terms in the same pass and, with `screen`, the
  /// collision screen (as kernels::evaluate_obstacle_costs; `verdicts` receives one per slot), orders the feasible
  /// ones by total cost and returns the best `k` (k = 0: all feasible). With `write_back` (implied by a screen), the
  /// batch's per-slot results (feasible, first violations, cost terms, total cost) are downloaded too, as the
  /// scalar float backend writes them, for the CPU stages that follow (the funnel). Throws InvalidInput for the
  /// problems the CPU stages reject and for CUDA errors (named).
  Results evaluate(soa::TrajectoryBatch& batch, const ReferencePathView& path, const EvaluationSettings& settings,
                   std::size_t k, bool write_back = false, const ObstacleSteps* obstacles = nullptr,
                   const ObstacleCostSettings& obstacle_settings = {}, const CollisionScreenDisks* screen = nullptr,
                   std::vector<ScreenVerdict>* verdicts = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fastfrenet::kernels::cuda
