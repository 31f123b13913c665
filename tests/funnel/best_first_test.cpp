// The obstacle stage in parts (kernels::ObstacleStage) and the best-first search over it
// (planner::run_funnel_best_first), against the whole-batch stages they replace: the same columns for every block
// that ran, the same choice, the same candidates checked.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <tuple>

#include "fastfrenet/funnel/funnel.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/evaluate.hpp"
#include "fastfrenet/kernels/path_lookup.hpp"
#include "fastfrenet/workload/reference_workload.hpp"
#include "test_support.hpp"

namespace ff = fastfrenet;

namespace {

/// The reference workload at one level with `count` obstacles placed as BENCHMARK.md's (or a given set), its
/// checker, road and the kernel's evaluation of the batch.
struct Scene {
  ff::planner::ReferenceWorkload w = ff::planner::reference_workload();
  std::vector<ff::planner::PredictedObstacle> predictions;
  ff::kernels::ObstacleSteps obstacles;
  ff::planner::CollisionChecker checker;
  ff::planner::RoadBoundary road;
  ff::kernels::ObstacleCostSettings cost;
  ff::planner::FunnelSettings fs;
  ff::kernels::Backend backend;
  int level;

  Scene(std::vector<ff::planner::PredictedObstacle> given, ff::kernels::Backend b, int lvl)
      : predictions(std::move(given)),
        obstacles(ff::planner::to_obstacle_steps(predictions, w.evaluation.grid.points)),
        checker(ff::planner::CollisionChecker::from_predictions(predictions, w.evaluation.grid.points)),
        road(ff::planner::RoadBoundary::from_scenario(ff::planner::reference_road(w))),
        backend(b),
        level(lvl) {
    cost = {.ego_half_length = 0.5 * w.vehicle.length, .ego_half_width = 0.5 * w.vehicle.width};
    fs.ego_half_length = cost.ego_half_length, fs.ego_half_width = cost.ego_half_width;
  }
  Scene(std::size_t count, ff::kernels::Backend b, int lvl)
      : Scene(ff::planner::reference_predictions(ff::planner::reference_workload(), count), b, lvl) {}

  void evaluate(ff::soa::TrajectoryBatch& batch) const {
    ff::planner::fill_batch(ff::planner::reference_grid(level, w.state, w.sampling), w.state, w.sampling, batch);
    ff::kernels::evaluate(batch, w.path.view(), w.evaluation, backend);
  }
  ff::planner::FunnelWorld world(const std::vector<ff::kernels::ScreenVerdict>& verdicts) const {
    return {&checker, &road, &obstacles, &predictions, &verdicts};
  }
  /// Both searches on fresh evaluations of the batch: `full` the whole-batch stages (obstacle terms with the
  /// screen, ordering, funnel) into `a`, `best` the best-first search into `b`.
  struct Compared {
    ff::soa::TrajectoryBatch a, b;
    std::vector<ff::kernels::ScreenVerdict> va, vb;
    ff::kernels::ObstacleStage stage;
    ff::planner::FunnelResult full, best;
  };
  void compare(const ff::planner::FunnelSettings& settings, Compared& c) const {
    evaluate(c.a);
    ff::kernels::evaluate_obstacle_costs(c.a, w.path.view(), w.evaluation, obstacles, cost, backend, nullptr,
                                         &checker.screen_disks(), &c.va);
    std::vector<std::uint32_t> order;
    ff::kernels::order_trajectories(c.a, order);
    c.full = ff::planner::run_funnel(c.a, order, w.path.view(), w.evaluation, backend, world(c.va), settings);
    evaluate(c.b);
    c.stage.begin(c.b, w.path.view(), w.evaluation, obstacles, cost, backend, nullptr, &checker.screen_disks(), &c.vb);
    c.best = ff::planner::run_funnel_best_first(c.b, c.stage, order, w.path.view(), w.evaluation, backend,
                                                world(c.vb), settings);
  }
};

std::string name(const ff::kernels::Backend& b) {
  return std::string(ff::kernels::isa_name(b.isa)) + " " + std::string(ff::kernels::precision_name(b.precision));
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_same_slot(const ff::soa::TrajectoryBatch& a, const ff::soa::TrajectoryBatch& b,
                      const std::vector<ff::kernels::ScreenVerdict>& va,
                      const std::vector<ff::kernels::ScreenVerdict>& vb, std::uint32_t s) {
  EXPECT_TRUE(same_bits(a.total_cost[s], b.total_cost[s])) << "slot " << s << ": " << a.total_cost[s] << " vs " << b.total_cost[s];
  for (std::size_t t = ff::soa::kNumKernelCostTerms; t < ff::soa::kNumCostTerms; ++t)
    EXPECT_EQ(a.cost[t][s], b.cost[t][s]) << "slot " << s << " term " << t;
  EXPECT_EQ(va[s], vb[s]) << "slot " << s;
}

}  // namespace

TEST(ObstacleStage, PartsGiveWhatTheWholeBatchPassGives) {
  for (const auto& backend : ff::test::supported_backends()) {
    SCOPED_TRACE(name(backend));
    const Scene scene(6, backend, 3);
    ff::soa::TrajectoryBatch whole, parts;
    std::vector<ff::kernels::ScreenVerdict> v_whole, v_parts;
    scene.evaluate(whole);
    ff::kernels::evaluate_obstacle_costs(whole, scene.w.path.view(), scene.w.evaluation, scene.obstacles, scene.cost,
                                         backend, nullptr, &scene.checker.screen_disks(), &v_whole);
    std::size_t proven = 0;  // a proven collision's obstacle terms read +inf, as its total cost does
    for (std::uint32_t s = 0; s < whole.slot_size(); ++s) {
      if (whole.is_padding(s) || v_whole[s] != ff::kernels::ScreenVerdict::hit) continue;
      ++proven;
      EXPECT_EQ(whole.total_cost[s], INFINITY) << "slot " << s;
      for (std::size_t t = ff::soa::kNumKernelCostTerms; t < ff::soa::kNumCostTerms; ++t)
        EXPECT_EQ(whole.cost[t][s], INFINITY) << "slot " << s << " term " << t;
    }
    EXPECT_GT(proven, 0u);
    scene.evaluate(parts);
    const std::vector<double> kernel_cost(parts.total_cost.begin(), parts.total_cost.end());
    ff::kernels::ObstacleStage stage;
    stage.begin(parts, scene.w.path.view(), scene.w.evaluation, scene.obstacles, scene.cost, backend, nullptr,
                &scene.checker.screen_disks(), &v_parts);
    // Three rounds of random slots (repeats and slots of vectors that already ran included), then the rest.
    std::mt19937 rng(7);
    std::uniform_int_distribution<std::uint32_t> any(0, static_cast<std::uint32_t>(parts.slot_size() - 1));
    std::vector<int> reported(parts.slot_size(), 0);
    std::size_t screened_only_slots = 0;  // final as proven collisions in vectors whose terms did not run
    for (int round = 0; round < 3; ++round) {
      std::vector<std::uint32_t> slots(40), ran;
      for (auto& s : slots) s = any(rng);
      slots.push_back(slots.front());
      stage.evaluate_slots(slots, &ran);
      for (std::uint32_t s : ran) ++reported[s];
      for (std::uint32_t s : slots) EXPECT_TRUE(stage.evaluated(s));
      for (std::uint32_t s = 0; s < parts.slot_size(); ++s) {
        if (parts.is_padding(s)) continue;
        EXPECT_EQ(reported[s], stage.evaluated(s) ? 1 : 0) << "slot " << s << ": `ran` names each final slot once";
        if (stage.evaluated(s)) {
          expect_same_slot(whole, parts, v_whole, v_parts, s);
        } else {
          EXPECT_EQ(parts.total_cost[s], kernel_cost[s]) << "slot " << s << " is not final: the kernel's cost stays";
          EXPECT_EQ(v_parts[s], ff::kernels::ScreenVerdict::unknown);
          EXPECT_EQ(parts.cost[ff::soa::kNumKernelCostTerms][s], 0.0f);
        }
      }
      if (HasFailure()) return;
    }
    // Some vectors stopped after the screen: their proven collisions are final, their other slots are not (with
    // one lane per vector a proven slot is its whole vector).
    const std::uint32_t w = static_cast<std::uint32_t>(stage.vector_slots());
    for (std::uint32_t s = 0; s < parts.slot_size(); ++s) {
      bool other_open = false;
      for (std::uint32_t t = s / w * w; t < s / w * w + w; ++t) other_open = other_open || (!parts.is_padding(t) && !stage.evaluated(t));
      screened_only_slots += !parts.is_padding(s) && stage.evaluated(s) && other_open;
    }
    if (w > 1) EXPECT_GT(screened_only_slots, 0u) << "no vector stopped after the screen: the test does not see that path";
    EXPECT_LE(stage.evaluated_vectors(), stage.screened_vectors());
    EXPECT_LT(stage.evaluated_vectors(), stage.vectors());
    stage.evaluate_rest();
    EXPECT_EQ(stage.evaluated_vectors(), stage.vectors());
    EXPECT_EQ(stage.screened_vectors(), stage.vectors());
    for (std::uint32_t s = 0; s < parts.slot_size(); ++s)
      if (!parts.is_padding(s)) expect_same_slot(whole, parts, v_whole, v_parts, s);
  }
}

TEST(ObstacleStage, RejectsBadUse) {
  const Scene scene(3, ff::test::kReference, 1);
  ff::kernels::ObstacleStage stage;
  const std::uint32_t slot = 0;
  EXPECT_THROW(stage.evaluate_slots(std::span(&slot, 1)), ff::InvalidInput) << "before begin()";
  EXPECT_THROW(stage.evaluate_rest(), ff::InvalidInput);
  ff::kernels::ObstacleStage moved_to(std::move(stage));
  EXPECT_THROW(stage.evaluate_rest(), ff::InvalidInput) << "a moved-from stage";  // NOLINT(bugprone-use-after-move)
  stage = std::move(moved_to);
  ff::soa::TrajectoryBatch batch;
  scene.evaluate(batch);
  stage.begin(batch, scene.w.path.view(), scene.w.evaluation, scene.obstacles, scene.cost, scene.backend);
  const std::uint32_t outside = static_cast<std::uint32_t>(batch.slot_size());
  EXPECT_THROW(stage.evaluate_slots(std::span(&outside, 1)), ff::InvalidInput);
  std::vector<ff::kernels::ScreenVerdict> verdicts;
  EXPECT_THROW(stage.begin(batch, scene.w.path.view(), scene.w.evaluation, scene.obstacles, scene.cost, scene.backend,
                           nullptr, &scene.checker.screen_disks(), nullptr),
               ff::InvalidInput)
      << "a screen without a verdict vector";
}

TEST(BestFirst, ChoosesWhatTheWholeBatchStagesChoose) {
  // chunk 1: rounds that the cheapest exact cost cuts to single candidates.
  std::size_t cases = 0, fewer = 0, most_rounds = 0;
  for (const auto& backend : ff::test::supported_backends())
    for (int level : {0, 2, 3})
      for (std::size_t count : {1u, 3u, 6u, 30u})
        for (double max_risk : {std::numeric_limits<double>::infinity(), 0.02})
          for (std::size_t chunk : {16u, 1u}) {
          // chunk 1 also sorts the order one step at a time (order_prefix 1: order_more after every entry read).
          SCOPED_TRACE(name(backend) + ", level " + std::to_string(level) + ", " + std::to_string(count) +
                       " obstacles, max_risk " + std::to_string(max_risk) + ", chunk " + std::to_string(chunk));
          const Scene scene(count, backend, level);
          auto settings = scene.fs;
          settings.max_risk = max_risk;
          settings.chunk = chunk;
          settings.order_prefix = chunk == 1 ? 1 : 0;
          Scene::Compared c;
          scene.compare(settings, c);
          const auto &full = c.full, &best = c.best;
          const auto &a = c.a, &b = c.b;
          ASSERT_EQ(full.outcome, best.outcome);
          EXPECT_EQ(full.slot, best.slot);
          EXPECT_EQ(full.stats.feasible, best.stats.feasible);
          EXPECT_EQ(full.stats.checked, best.stats.checked);
          EXPECT_EQ(full.stats.rejected_collision, best.stats.rejected_collision);
          EXPECT_EQ(full.stats.rejected_road, best.stats.rejected_road);
          EXPECT_EQ(full.stats.rejected_risk, best.stats.rejected_risk);
          EXPECT_EQ(full.stats.screened_hits, best.stats.screened_hits);
          EXPECT_EQ(full.stats.screened_clear, best.stats.screened_clear);
          EXPECT_TRUE(same_bits(full.risk, best.risk));
          if (full.slot != ff::soa::TrajectoryBatch::kPaddingSlot) {
            EXPECT_TRUE(same_bits(a.total_cost[full.slot], b.total_cost[best.slot]));
            ASSERT_EQ(best.states.size(), 1u);
            EXPECT_EQ(best.states.slot(0), best.slot);
          }
          EXPECT_EQ(best.stats.vectors, b.slot_size() / ff::kernels::backend_lane_width(backend));
          EXPECT_GE(best.stats.ordered, 1u);
          EXPECT_LE(best.stats.ordered, b.trajectory_count);
          ++cases, fewer += best.stats.vectors_evaluated < best.stats.vectors;
          most_rounds = std::max(most_rounds, best.stats.rounds);
        }
  std::printf("%zu cases, %zu with part of the batch through the obstacle stage, up to %zu rounds\n", cases, fewer,
              most_rounds);
  EXPECT_GT(fewer, cases / 3) << "the search should usually stop before the whole batch";
}

/// The reference workload with obstacles ahead (BENCHMARK.md's placement): at level 2 nearly all of the cheapest
/// candidates are collisions the screen proves, and the search runs the terms of the few vectors that hold anything
/// else (the work counts are deterministic: a regression guard for the stage's cost, not a timing).
TEST(BestFirst, RunsTheTermsOfFewVectorsWhereTheCheapestCandidatesAreProvenCollisions) {
  for (const auto& backend : ff::test::supported_backends()) {
    if (ff::kernels::backend_lane_width(backend) < 8) continue;  // with one lane a proven slot is its whole vector
    SCOPED_TRACE(name(backend));
    const Scene scene(30, backend, 2);
    Scene::Compared c;
    scene.compare(scene.fs, c);
    ASSERT_EQ(c.best.outcome, ff::planner::FunnelOutcome::optimal);
    EXPECT_EQ(c.full.slot, c.best.slot);
    EXPECT_LT(c.best.stats.vectors_screened, c.best.stats.vectors);
    EXPECT_LE(4 * c.best.stats.vectors_evaluated, c.best.stats.vectors_screened)
        << c.best.stats.vectors_evaluated << " of " << c.best.stats.vectors_screened << " screened vectors ran their terms";
    std::size_t proven = 0;
    for (std::uint32_t s = 0; s < c.b.slot_size(); ++s) proven += c.vb[s] == ff::kernels::ScreenVerdict::hit;
    EXPECT_GT(proven, 100u);
  }
}

/// A wall of parked cars across the road 6 m ahead: every candidate collides, the search runs every vector and
/// makes the whole-batch funnel's emergency choice.
TEST(BestFirst, FallsBackToTheWholeBatchWhenNothingPasses) {
  const ff::planner::ReferenceWorkload w = ff::planner::reference_workload();
  std::vector<ff::planner::PredictedObstacle> wall;
  for (int k = 0; k < 5; ++k) {
    ff::planner::PredictedObstacle o;
    o.id = 50 + k, o.type = "parkedVehicle", o.length = 4.5, o.width = 2.2;
    ff::planner::type_properties(o.type, o.mass, o.vulnerable);
    const auto r = ff::kernels::scalar::sample_reference(w.path.view(), w.state.s + 6.0, true);
    for (std::size_t i = 0; i < w.evaluation.grid.points; ++i) {
      ff::planner::PredictedState p;
      const double d = -4.4 + 2.2 * k;
      p.position = {r.x - d * r.sin_theta, r.y + d * r.cos_theta};
      p.orientation = r.theta + 1.5707963;
      p.cov_xx = p.cov_yy = 0.09;
      o.states.push_back(p);
    }
    wall.push_back(o);
  }
  // Also with chunk 1 at level 3 (rounds of single candidates).
  for (const auto& [backend, level, chunk] : {std::tuple{ff::test::kReference, 2, std::size_t{16}},
                                              std::tuple{ff::test::supported_backends().back(), 2, std::size_t{16}},
                                              std::tuple{ff::test::kReference, 3, std::size_t{1}}}) {
    SCOPED_TRACE(name(backend) + ", level " + std::to_string(level) + ", chunk " + std::to_string(chunk));
    const Scene scene(wall, backend, level);
    auto settings = scene.fs;
    settings.chunk = chunk;
    Scene::Compared c;
    scene.compare(settings, c);
    const auto &full = c.full, &best = c.best;
    ASSERT_EQ(full.outcome, ff::planner::FunnelOutcome::emergency_risk);
    EXPECT_EQ(best.outcome, full.outcome);
    EXPECT_EQ(best.slot, full.slot);
    EXPECT_EQ(best.stats.checked, full.stats.checked);
    EXPECT_EQ(best.stats.rejected_collision, full.stats.rejected_collision);
    EXPECT_TRUE(same_bits(best.risk, full.risk));
    EXPECT_EQ(best.stats.vectors_evaluated, best.stats.vectors);
  }
}
