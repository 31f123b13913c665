// The CUDA backend against the scalar reference on the reference workload (levels 0-3 and the variants of the
// backend-equivalence test): the device runs the scalar float path of the same math without FMA contraction
// (--fmad=false), so verdicts, first violations and costs equal the scalar float backend's, and the best k
// trajectories are its order's first k up to ties. Skipped, with the reason, where no CUDA device is present (the
// development and CI machines compile this and skip it).

#include "fastfrenet/kernels/cuda/evaluator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fastfrenet/funnel/collision.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/evaluate.hpp"
#include "fastfrenet/kernels/obstacles.hpp"
#include "fastfrenet/kernels/ordering.hpp"
#include "fastfrenet/workload/reference_workload.hpp"
#include "test_support.hpp"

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

using Variant = ff::test::WorkloadVariant;

TEST(Cuda, MatchesTheScalarFloatReference) {
  if (!cuda::available()) GTEST_SKIP() << "GPU validation skipped: " << cuda::device_description();
  std::printf("device: %s\n", cuda::device_description().c_str());
  const auto w = ff::planner::reference_workload();
  cuda::Evaluator gpu;
  const Variant variants[] = {{"level0", 0, 10.0, 0.2, false},          {"level1", 1, 10.0, 0.2, false},
                              {"level2", 2, 10.0, 0.2, false},          {"level3", 3, 10.0, 0.2, false},
                              {"low_velocity_mode", 2, 1.0, 0.2, false}, {"fast_off_centre", 3, 25.0, -1.3, false},
                              {"position_sampling", 2, 10.0, 0.2, true}};
  for (const Variant& v : variants) {
    SCOPED_TRACE(v.name);
    ff::soa::TrajectoryBatch cpu_batch = ff::test::make_variant_batch(w, v), gpu_batch = ff::test::make_variant_batch(w, v);
    ff::kernels::evaluate(cpu_batch, w.path.view(), w.evaluation, {ff::kernels::Precision::float32, ff::kernels::Isa::scalar});
    std::vector<std::uint32_t> order;
    ff::kernels::order_trajectories(cpu_batch, order);
    const std::size_t k = 16;
    // Twice: the second call replays the captured graph.
    for (int call = 0; call < 2; ++call) {
      const cuda::Results r = gpu.evaluate(gpu_batch, w.path.view(), w.evaluation, k, /*write_back=*/true);
      std::size_t cpu_feasible = 0, verdicts_differ = 0, violations_differ = 0;
      double worst_rel = 0.0;
      for (std::size_t s = 0; s < cpu_batch.slot_size(); ++s) {
        if (cpu_batch.is_padding(s)) continue;
        cpu_feasible += cpu_batch.feasible[s];
        verdicts_differ += cpu_batch.feasible[s] != gpu_batch.feasible[s];
        for (std::size_t c = 0; c < ff::soa::kNumChecks; ++c)
          violations_differ += cpu_batch.first_violation[c][s] != gpu_batch.first_violation[c][s];
        if (!cpu_batch.feasible[s]) continue;  // costs of infeasible ones may be wild (v ~ 0.001)
        for (std::size_t c = 0; c < ff::soa::kNumKernelCostTerms; ++c) {
          const double a = cpu_batch.cost[c][s], b = gpu_batch.cost[c][s];
          worst_rel = std::max(worst_rel, std::abs(a - b) / std::max(1.0, std::abs(a)));
        }
        const double a = cpu_batch.total_cost[s], b = gpu_batch.total_cost[s];
        worst_rel = std::max(worst_rel, std::abs(a - b) / std::max(1.0, std::abs(a)));
      }
      std::printf("%-18s call %d: %5zu trajectories, %5zu feasible, verdicts differ %zu, first violations differ %zu, "
                  "worst relative cost error %.2e, kernel %.4f ms, end to end %.4f ms\n",
                  v.name, call, cpu_batch.trajectory_count, cpu_feasible, verdicts_differ, violations_differ, worst_rel,
                  r.timing.kernel_ms, r.timing.total_ms);
      EXPECT_EQ(verdicts_differ, 0u);
      EXPECT_EQ(violations_differ, 0u);
      EXPECT_EQ(r.feasible, cpu_feasible);
      EXPECT_LT(worst_rel, 1e-6);  // the same float operations in the same order: rounding-level differences at most
      // The best k: the CPU order's first k, up to costs that tie.
      ASSERT_EQ(r.top.size(), std::min(k, cpu_feasible));
      for (std::size_t i = 0; i < r.top.size(); ++i) {
        const double cpu_cost = cpu_batch.total_cost[order[i]];
        EXPECT_NEAR(r.top_cost[i], cpu_cost, 1e-6 * std::max(1.0, cpu_cost)) << "rank " << i;
        if (r.top[i] != order[i]) {  // a tie: the two costs agree
          EXPECT_NEAR(cpu_batch.total_cost[r.top[i]], cpu_cost, 1e-6 * std::max(1.0, cpu_cost)) << "rank " << i;
        }
      }
    }
  }
}

TEST(Cuda, ObstacleTermsMatchTheScalarFloatStage) {
  if (!cuda::available()) GTEST_SKIP() << "GPU validation skipped: " << cuda::device_description();
  auto w = ff::planner::reference_workload();
  w.evaluation.weights[ff::soa::CostTerm::distance_to_obstacles] = 0.5;
  w.evaluation.weights[ff::soa::CostTerm::mahalanobis] = 0.1;
  cuda::Evaluator gpu;
  const ff::kernels::Backend scalar_float{ff::kernels::Precision::float32, ff::kernels::Isa::scalar};
  for (std::size_t count : {3u, 30u}) {
    const auto obstacles = ff::planner::reference_obstacles(w, count);
    const ff::kernels::ObstacleCostSettings cs{.ego_half_length = 0.5 * w.vehicle.length,
                                               .ego_half_width = 0.5 * w.vehicle.width};
    const Variant v{"level3", 3, 10.0, 0.2, false};
    ff::soa::TrajectoryBatch ref = ff::test::make_variant_batch(w, v), dev_batch = ff::test::make_variant_batch(w, v);
    ff::kernels::evaluate(ref, w.path.view(), w.evaluation, scalar_float);
    ff::kernels::evaluate_obstacle_costs(ref, w.path.view(), w.evaluation, obstacles, cs, scalar_float);
    const auto r = gpu.evaluate(dev_batch, w.path.view(), w.evaluation, 16, true, &obstacles, cs);
    double worst = 0.0;
    std::size_t differ = 0;
    for (std::size_t s = 0; s < ref.slot_size(); ++s) {
      if (ref.is_padding(s)) continue;
      differ += ref.feasible[s] != dev_batch.feasible[s];
      if (!ref.feasible[s]) continue;
      for (std::size_t c = 0; c < ff::soa::kNumCostTerms; ++c)
        worst = std::max(worst, static_cast<double>(std::abs(ref.cost[c][s] - dev_batch.cost[c][s]) /
                                                    std::max(1.0f, std::abs(ref.cost[c][s]))));
      worst = std::max(worst, std::abs(ref.total_cost[s] - dev_batch.total_cost[s]) / std::max(1.0, std::abs(ref.total_cost[s])));
    }
    std::printf("%zu obstacles: verdicts differ %zu, worst relative cost error %.2e, kernel %.4f ms, end to end %.4f ms\n",
                count, differ, worst, r.timing.kernel_ms, r.timing.total_ms);
    EXPECT_EQ(differ, 0u);
    // exp and erf on the device may differ from the host's in the last bits: float tolerance for these terms.
    EXPECT_LT(worst, 1e-5);
    std::vector<std::uint32_t> order;
    ff::kernels::order_trajectories(ref, order);
    ASSERT_FALSE(r.top.empty());
    EXPECT_NEAR(ref.total_cost[r.top[0]], ref.total_cost[order[0]], 1e-5 * std::max(1.0, ref.total_cost[order[0]]));
  }
}

TEST(Cuda, CollisionScreenMatchesTheScalarFloatStage) {
  if (!cuda::available()) GTEST_SKIP() << "GPU validation skipped: " << cuda::device_description();
  const ff::test::ScreenedReference reference(6);
  ff::soa::TrajectoryBatch dev_batch = reference.fresh();
  std::vector<ff::kernels::ScreenVerdict> dev_verdicts;
  cuda::Evaluator gpu;
  for (int call = 0; call < 2; ++call) {
    gpu.evaluate(dev_batch, reference.w.path.view(), reference.w.evaluation, 16, true, &reference.obstacles,
                 reference.cs, &reference.checker.screen_disks(), &dev_verdicts);
    std::size_t differ = 0;
    for (std::size_t s = 0; s < reference.batch.slot_size(); ++s)
      if (!reference.batch.is_padding(s)) differ += reference.verdicts[s] != dev_verdicts[s];
    std::printf("screen call %d: verdicts differ %zu\n", call, differ);
    EXPECT_EQ(differ, 0u);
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
