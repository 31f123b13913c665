// The CUDA backend's decomposition of the fused kernel (kernels/cuda/src/group_block.hpp: group shape by one
// thread, the group table one point per thread with the smallest off-path point kept, then one thread per
// trajectory with float lanes, and the ordering keys) run on the host, block by block, against the scalar float
// backend: bit-identical results. This checks the GPU path's logic on machines without a GPU; cuda_test.cpp checks
// the device itself where one exists.

#include "group_block.hpp"  // first: it sets the math's target namespace (cuda_device)

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <numeric>

#include "fastfrenet/funnel/collision.hpp"
#include "fastfrenet/kernels/batch_pointers.hpp"
#include "fastfrenet/kernels/evaluate.hpp"
#include "fastfrenet/kernels/obstacles.hpp"
#include "fastfrenet/kernels/ordering.hpp"
#include "fastfrenet/workload/reference_workload.hpp"
#include "test_support.hpp"

namespace ff = fastfrenet;
namespace dev = ff::kernels::cuda_device;

namespace {

/// What the device does for one batch, with the blocks and threads as loops (threads of a step in reverse order,
/// so nothing may depend on their order).
void emulate(ff::soa::TrajectoryBatch& batch, const ff::kernels::ReferencePathView& path,
             const ff::kernels::EvaluationSettings& settings, const ff::kernels::ObstacleSteps* obstacles = nullptr,
             const ff::kernels::ObstacleCostSettings& cs = {}, const ff::kernels::CollisionScreenDisks* screen = nullptr,
             std::vector<ff::kernels::ScreenVerdict>* verdicts = nullptr) {
  dev::DeviceParams p{};
  std::vector<dev::ObstaclePoint<float>> points;
  if (obstacles) {  // as the evaluator stages them
    batch.feasible.assign(batch.slot_size(), 0);
    batch.total_cost.assign(batch.slot_size(), 0.0);
    p.ob = ff::kernels::obstacle_pointers(batch, path, settings, *obstacles, cs, screen != nullptr);
    if (screen) {
      p.screen = ff::kernels::screen_pointers(batch, settings, *screen, cs.ego_half_length, cs.ego_half_width, *verdicts);
      p.ob.screen = &p.screen;
    }
    points.resize(p.ob.obstacles * p.ob.steps);
    dev::convert_obstacle_points(p.ob, points.data());
    p.points = points.data();
    p.with_obstacles = true;
    batch.enable_obstacle_terms();
  }
  p.b = ff::kernels::batch_pointers(batch);
  p.path = path;
  p.settings = settings;
  p.slots = static_cast<std::uint32_t>(batch.slot_size());
  auto tables = std::make_unique<dev::BlockTables>();
  const std::size_t n = settings.grid.points;
  for (std::size_t g = 0; g < batch.group_size(); ++g) {
    dev::block_begin(p, g, *tables);
    for (std::size_t i = n; i-- > 0;)
      if (!dev::block_point(p, g, i, *tables)) tables->path_bad = std::min<unsigned>(tables->path_bad, static_cast<unsigned>(i));
    for (std::size_t j = batch.group_count[g]; j-- > 0;) dev::block_lane(p, g, j, *tables);
  }
}

using Variant = ff::test::WorkloadVariant;

TEST(CudaBlockEmulation, EqualsTheScalarFloatBackendBitForBit) {
  const auto w = ff::planner::reference_workload();
  const double near_end = w.path.s_end() - 25.0;  // 10 m/s x 3 s runs off the 300 m road
  const Variant variants[] = {{"level0", 0, 10.0, 0.2, false},          {"level2", 2, 10.0, 0.2, false},
                              {"level4", 4, 10.0, 0.2, false},          {"low_velocity_mode", 2, 1.0, 0.2, false},
                              {"fast_off_centre", 3, 25.0, -1.3, false}, {"position_sampling", 2, 10.0, 0.2, true},
                              {"leaves_the_path", 2, 10.0, 0.2, false, near_end}};
  for (const Variant& v : variants) {
    SCOPED_TRACE(v.name);
    ff::soa::TrajectoryBatch ref = ff::test::make_variant_batch(w, v), emu = ff::test::make_variant_batch(w, v);
    ff::kernels::evaluate(ref, w.path.view(), w.evaluation, {ff::kernels::Precision::float32, ff::kernels::Isa::scalar});
    emulate(emu, w.path.view(), w.evaluation);
    std::size_t feasible = 0, off_path = 0;
    for (std::size_t s = 0; s < ref.slot_size(); ++s) {
      if (ref.is_padding(s)) continue;  // the device never evaluates padding slots (they read infeasible)
      feasible += ref.feasible[s];
      off_path += ref.first_violation[0][s] != ff::soa::kNoViolation;
      ASSERT_EQ(ref.feasible[s], emu.feasible[s]) << "slot " << s;
      for (std::size_t c = 0; c < ff::soa::kNumChecks; ++c) ASSERT_EQ(ref.first_violation[c][s], emu.first_violation[c][s]) << "slot " << s;
      for (std::size_t c = 0; c < ff::soa::kNumKernelCostTerms; ++c)
        ASSERT_EQ(ref.cost[c][s], emu.cost[c][s]) << "slot " << s << " term " << c;  // NaN-free on these workloads
      ASSERT_EQ(ref.total_cost[s], emu.total_cost[s]) << "slot " << s;
    }
    EXPECT_GT(feasible, 0u);
    if (v.s0 > 0.0) {
      EXPECT_GT(off_path, 0u) << "the late start must exercise the off-path check";
    }
    // The ordering keys sorted as the device sorts them (stable by slot) give the CPU order's feasible prefix.
    dev::DeviceParams p{};
    p.b = ff::kernels::batch_pointers(emu);
    p.slots = static_cast<std::uint32_t>(emu.slot_size());
    std::vector<double> keys(emu.slot_size());
    std::size_t key_feasible = 0;
    for (std::uint32_t s = 0; s < p.slots; ++s) {
      bool ok = false;
      keys[s] = dev::order_key(p, s, ok);
      key_feasible += ok;
    }
    EXPECT_EQ(key_feasible, feasible);
    std::vector<std::uint32_t> by_key(emu.slot_size());
    std::iota(by_key.begin(), by_key.end(), 0u);
    std::stable_sort(by_key.begin(), by_key.end(), [&](auto a, auto b) { return keys[a] < keys[b]; });
    std::vector<std::uint32_t> order;
    ff::kernels::order_trajectories(ref, order);
    for (std::size_t i = 0; i < feasible; ++i)
      ASSERT_EQ(ref.total_cost[by_key[i]], ref.total_cost[order[i]]) << "rank " << i;  // equal up to exact ties
  }
}

TEST(CudaBlockEmulation, ObstacleTermsInTheSamePassEqualTheScalarFloatStage) {
  auto w = ff::planner::reference_workload();
  w.evaluation.weights[ff::soa::CostTerm::distance_to_obstacles] = 0.5;  // every obstacle term integrated
  w.evaluation.weights[ff::soa::CostTerm::mahalanobis] = 0.1;
  for (std::size_t count : {3u, 12u}) {
    SCOPED_TRACE(count);
    const ff::kernels::ObstacleSteps obstacles = ff::planner::reference_obstacles(w, count);
    const ff::kernels::ObstacleCostSettings cs{.ego_half_length = 0.5 * w.vehicle.length,
                                               .ego_half_width = 0.5 * w.vehicle.width};
    const Variant v{"level3", 3, 10.0, 0.2, false};
    ff::soa::TrajectoryBatch ref = ff::test::make_variant_batch(w, v), emu = ff::test::make_variant_batch(w, v);
    const ff::kernels::Backend scalar_float{ff::kernels::Precision::float32, ff::kernels::Isa::scalar};
    ff::kernels::evaluate(ref, w.path.view(), w.evaluation, scalar_float);
    ff::kernels::evaluate_obstacle_costs(ref, w.path.view(), w.evaluation, obstacles, cs, scalar_float);
    emulate(emu, w.path.view(), w.evaluation, &obstacles, cs);
    std::size_t touched = 0;
    for (std::size_t s = 0; s < ref.slot_size(); ++s) {
      if (ref.is_padding(s)) continue;
      ASSERT_EQ(ref.feasible[s], emu.feasible[s]) << "slot " << s;
      for (std::size_t c = 0; c < ff::soa::kNumCostTerms; ++c) ASSERT_EQ(ref.cost[c][s], emu.cost[c][s]) << "slot " << s << " term " << c;
      ASSERT_EQ(ref.total_cost[s], emu.total_cost[s]) << "slot " << s;
      touched += ref.cost[ff::soa::kNumKernelCostTerms][s] > 0.0f;
    }
    EXPECT_GT(touched, 10u) << "the obstacles must add collision probability somewhere";
  }
}

// The device tests every obstacle and disk at every point; the CPU stage only those its group lists keep
// (GroupNear): with 30 obstacles most are far, so this also checks that the lists leave nothing out.
TEST(CudaBlockEmulation, CollisionScreenInTheObstaclePassEqualsTheScalarFloatStage) {
  for (std::size_t count : {6u, 30u}) {
  SCOPED_TRACE(count);
  const ff::test::ScreenedReference reference(count);
  const auto& ref = reference.batch;
  const auto& ref_verdicts = reference.verdicts;
  ff::soa::TrajectoryBatch emu = reference.fresh();
  std::vector<ff::kernels::ScreenVerdict> emu_verdicts;
  emulate(emu, reference.w.path.view(), reference.w.evaluation, &reference.obstacles, reference.cs,
          &reference.checker.screen_disks(), &emu_verdicts);
  std::size_t hits = 0, clear = 0;
  for (std::size_t s = 0; s < ref.slot_size(); ++s) {
    if (ref.is_padding(s)) continue;
    ASSERT_EQ(ref_verdicts[s], emu_verdicts[s]) << "slot " << s;
    ASSERT_EQ(ref.total_cost[s], emu.total_cost[s]) << "slot " << s;
    for (std::size_t c = 0; c < ff::soa::kNumCostTerms; ++c) ASSERT_EQ(ref.cost[c][s], emu.cost[c][s]) << "slot " << s;
    hits += ref_verdicts[s] == ff::kernels::ScreenVerdict::hit;
    clear += ref_verdicts[s] == ff::kernels::ScreenVerdict::clear;
  }
  EXPECT_GT(hits, 0u) << "the obstacles must be hit by some trajectories";
  EXPECT_GT(clear, 0u);
  }
}

}  // namespace
