// The CUDA backend against the scalar reference on the reference workload (levels 0-3): identical feasibility
// verdicts and first violations, costs within float tolerance, the same best trajectories up to ties. Skipped, with
// the reason, where no CUDA device is present (the development and CI machines compile this and skip it).

#include "fastfrenet/kernels/cuda/evaluator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/evaluate.hpp"
#include "fastfrenet/kernels/ordering.hpp"
#include "fastfrenet/planner/reference_workload.hpp"

namespace ff = fastfrenet;
namespace cuda = ff::kernels::cuda;

namespace {

TEST(Cuda, WithoutADeviceTheEvaluatorSaysWhy) {
  if (cuda::available()) GTEST_SKIP() << "a CUDA device is present: " << cuda::device_description();
  EXPECT_FALSE(cuda::device_description().empty());
  try {
    cuda::Evaluator e;
    FAIL() << "constructing an Evaluator without a device must throw";
  } catch (const ff::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("cuda"), std::string::npos) << e.what();
  }
}

TEST(Cuda, MatchesTheScalarReferenceOnTheReferenceWorkload) {
  if (!cuda::available()) GTEST_SKIP() << "GPU validation skipped: " << cuda::device_description();
  std::printf("device: %s\n", cuda::device_description().c_str());
  const auto w = ff::planner::reference_workload();
  cuda::Evaluator gpu;
  for (int level = 0; level <= 3; ++level) {
    ff::soa::TrajectoryBatch cpu_batch, gpu_batch;
    const auto grid = ff::planner::reference_grid(level, w.state, w.sampling);
    ff::planner::fill_batch(grid, w.state, w.sampling, cpu_batch);
    ff::planner::fill_batch(grid, w.state, w.sampling, gpu_batch);
    ff::kernels::evaluate(cpu_batch, w.path.view(), w.evaluation, {ff::kernels::Precision::float64, ff::kernels::Isa::scalar});
    const std::size_t k = 16;
    // Twice: the second call replays the captured graph.
    for (int call = 0; call < 2; ++call) {
      const cuda::Results r = gpu.evaluate(gpu_batch, w.path.view(), w.evaluation, k, /*write_back=*/true);
      std::size_t cpu_feasible = 0, verdicts_differ = 0;
      double worst_rel = 0.0;
      for (std::size_t s = 0; s < cpu_batch.slot_size(); ++s) {
        if (cpu_batch.is_padding(s)) continue;
        cpu_feasible += cpu_batch.feasible[s];
        verdicts_differ += cpu_batch.feasible[s] != gpu_batch.feasible[s];
        for (std::size_t c = 0; c < ff::soa::kNumChecks; ++c)
          EXPECT_EQ(cpu_batch.first_violation[c][s], gpu_batch.first_violation[c][s]) << "level " << level << " slot " << s;
        const double a = cpu_batch.total_cost[s], b = gpu_batch.total_cost[s];
        if (std::isfinite(a)) worst_rel = std::max(worst_rel, std::abs(a - b) / std::max(1.0, std::abs(a)));
      }
      std::printf("level %d call %d: %zu trajectories, %zu feasible, verdicts differ %zu, worst relative cost error "
                  "%.2e, kernel %.4f ms, end to end %.4f ms\n",
                  level, call, cpu_batch.trajectory_count, cpu_feasible, verdicts_differ, worst_rel,
                  r.timing.kernel_ms, r.timing.total_ms);
      EXPECT_EQ(verdicts_differ, 0u);
      EXPECT_EQ(r.feasible, cpu_feasible);
      EXPECT_LT(worst_rel, 1e-4);
      // The best k: the CPU order's first k, up to costs that tie within float tolerance.
      std::vector<std::uint32_t> order;
      ff::kernels::order_trajectories(cpu_batch, order);
      ASSERT_EQ(r.top.size(), std::min(k, cpu_feasible));
      for (std::size_t i = 0; i < r.top.size(); ++i) {
        const double cpu_cost = cpu_batch.total_cost[order[i]];
        EXPECT_NEAR(r.top_cost[i], cpu_cost, 1e-4 * std::max(1.0, cpu_cost)) << "rank " << i;
        if (r.top[i] != order[i]) {  // a tie: the two costs agree within tolerance
          EXPECT_NEAR(cpu_batch.total_cost[r.top[i]], cpu_cost, 1e-4 * std::max(1.0, cpu_cost)) << "rank " << i;
        }
      }
    }
  }
}

TEST(Cuda, RejectsWhatTheCpuBackendRejects) {
  if (!cuda::available()) GTEST_SKIP() << "GPU validation skipped: " << cuda::device_description();
  const auto w = ff::planner::reference_workload();
  cuda::Evaluator gpu;
  ff::soa::TrajectoryBatch empty;
  EXPECT_THROW(gpu.evaluate(empty, w.path.view(), w.evaluation, 4), ff::InvalidInput);
  ff::soa::TrajectoryBatch batch;
  ff::planner::fill_batch(ff::planner::reference_grid(1, w.state, w.sampling), w.state, w.sampling, batch);
  auto bad = w.evaluation;
  bad.grid.dt = -1.0;
  EXPECT_THROW(gpu.evaluate(batch, w.path.view(), bad, 4), ff::InvalidInput);
}

}  // namespace
