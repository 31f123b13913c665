// The evaluation funnel on the reference workload: the collision screen never contradicts the exact check, the
// optimal trajectory is the cheapest one that passes, and the emergency trajectories are chosen when nothing does.

#include "fastfrenet/funnel/funnel.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/obstacle_terms.hpp"
#include "fastfrenet/kernels/ordering.hpp"
#include "fastfrenet/kernels/path_lookup.hpp"
#include "fastfrenet/workload/reference_workload.hpp"
#include "fixtures/shared_scenarios.hpp"
#include "test_support.hpp"

namespace ff = fastfrenet;
using Q = ff::soa::PointQuantity;

namespace {

struct FunnelScene {
  ff::planner::ReferenceWorkload w = ff::planner::reference_workload();
  std::vector<ff::planner::PredictedObstacle> predictions;
  ff::kernels::ObstacleSteps obstacles;
  ff::soa::TrajectoryBatch batch;
  std::vector<std::uint32_t> order;
  ff::planner::FunnelSettings fs;

  FunnelScene(std::size_t count, ff::kernels::Backend backend, int level = 2) {
    predictions = ff::planner::reference_predictions(w, count);
    obstacles = ff::planner::to_obstacle_steps(predictions, w.evaluation.grid.points);
    fs.ego_half_length = 0.5 * w.vehicle.length, fs.ego_half_width = 0.5 * w.vehicle.width;
    ff::planner::fill_batch(ff::planner::reference_grid(level, w.state, w.sampling), w.state, w.sampling, batch);
    ff::kernels::evaluate(batch, w.path.view(), w.evaluation, backend);
    ff::kernels::evaluate_obstacle_costs(batch, w.path.view(), w.evaluation, obstacles,
                                         {.ego_half_length = fs.ego_half_length, .ego_half_width = fs.ego_half_width},
                                         backend);
    ff::kernels::order_trajectories(batch, order);
  }
  ff::planner::PoseSequence poses(const ff::soa::PointStates& ps, std::size_t row) const {
    return {ps.row(Q::x, row), ps.row(Q::y, row), ps.row(Q::heading, row), fs.ego_half_length, fs.ego_half_width};
  }
  ff::planner::FunnelResult run(const ff::planner::FunnelWorld& world, const ff::planner::FunnelSettings& settings) {
    return ff::planner::run_funnel(batch, order, w.path.view(), w.evaluation, ff::test::kReference, world, settings);
  }
};

/// The scene's predicted obstacles as boxes, the three-lane road around the reference path, and the predictions.
struct PredictedWorld {
  ff::planner::CollisionChecker checker;
  ff::planner::RoadBoundary road;
  ff::planner::FunnelWorld world;
  explicit PredictedWorld(const FunnelScene& s)
      : checker(ff::planner::CollisionChecker::from_predictions(s.predictions, s.w.evaluation.grid.points)),
        road(ff::planner::RoadBoundary::from_scenario(ff::planner::reference_road(s.w))),
        world{&checker, &road, &s.obstacles, &s.predictions} {}
};

TEST(CollisionScreen, NeverContradictsTheExactCheckOnAnyBackend) {
  for (const auto& backend : ff::test::supported_backends()) {
    SCOPED_TRACE(std::string(ff::kernels::isa_name(backend.isa)) + " " +
                 std::string(ff::kernels::precision_name(backend.precision)));
    FunnelScene s(6, backend);
    const auto checker = ff::planner::CollisionChecker::from_predictions(s.predictions, s.w.evaluation.grid.points);
    std::vector<ff::kernels::ScreenVerdict> verdict;
    ff::kernels::screen_collisions(s.batch, s.w.path.view(), s.w.evaluation, checker.screen_disks(),
                                   s.fs.ego_half_length, s.fs.ego_half_width, backend, verdict);
    std::vector<std::uint32_t> slots;
    for (std::uint32_t slot : s.order)
      if (s.batch.feasible[slot]) slots.push_back(slot);
    ff::soa::PointStates ps;
    ff::kernels::evaluate_states(s.batch, slots, s.w.path.view(), s.w.evaluation, ff::test::kReference, ps);
    std::size_t hits = 0, clear = 0, collide = 0;
    for (std::size_t k = 0; k < slots.size(); ++k) {
      const bool exact = checker.first_collision(s.poses(ps, k)).has_value();
      collide += exact;
      const auto v = verdict[slots[k]];
      if (v == ff::kernels::ScreenVerdict::hit) {
        ++hits;
        EXPECT_TRUE(exact) << "slot " << slots[k];
      }
      if (v == ff::kernels::ScreenVerdict::clear) {
        ++clear;
        EXPECT_FALSE(exact) << "slot " << slots[k];
      }
    }
    EXPECT_GT(hits, collide * 8 / 10) << "the screen should settle most collisions";
    EXPECT_GT(clear, 0u);
  }
}

TEST(CollisionScreen, ProvesCollisionsBetweenStepsThatTheExactCheckFinds) {
  // An obstacle that passes the ego between two steps overlaps it at no step: only the sweeps' capsules
  // (CollisionScreenDisks::inner_prev) prove those collisions. With them the screen proves at least what it proves
  // without, more on the reference workload, and every hit is one of the exact check's.
  for (const auto& backend : ff::test::supported_backends()) {
    SCOPED_TRACE(std::string(ff::kernels::isa_name(backend.isa)) + " " +
                 std::string(ff::kernels::precision_name(backend.precision)));
    FunnelScene s(3, backend, 3);
    const auto checker = ff::planner::CollisionChecker::from_predictions(s.predictions, s.w.evaluation.grid.points);
    ff::kernels::CollisionScreenDisks steps_only = checker.screen_disks();
    ASSERT_EQ(steps_only.inner_prev.size(), steps_only.inner_x.size());
    steps_only.inner_prev.clear();
    std::vector<ff::kernels::ScreenVerdict> with_sweeps, without;
    ff::kernels::screen_collisions(s.batch, s.w.path.view(), s.w.evaluation, checker.screen_disks(),
                                   s.fs.ego_half_length, s.fs.ego_half_width, backend, with_sweeps);
    ff::kernels::screen_collisions(s.batch, s.w.path.view(), s.w.evaluation, steps_only, s.fs.ego_half_length,
                                   s.fs.ego_half_width, backend, without);
    std::vector<std::uint32_t> gained;
    for (std::uint32_t slot : s.order) {
      if (!s.batch.feasible[slot]) continue;
      if (without[slot] == ff::kernels::ScreenVerdict::hit) EXPECT_EQ(with_sweeps[slot], ff::kernels::ScreenVerdict::hit);
      if (with_sweeps[slot] == ff::kernels::ScreenVerdict::hit && without[slot] != ff::kernels::ScreenVerdict::hit)
        gained.push_back(slot);
    }
    ASSERT_GT(gained.size(), 0u);
    ff::soa::PointStates ps;
    ff::kernels::evaluate_states(s.batch, gained, s.w.path.view(), s.w.evaluation, ff::test::kReference, ps);
    std::size_t between_steps = 0;
    for (std::size_t k = 0; k < gained.size(); ++k) {
      const auto poses = s.poses(ps, k);
      EXPECT_TRUE(checker.first_collision(poses).has_value()) << "slot " << gained[k];
      // ... in an interval whose ends do not overlap: the boxes at the steps are apart from every obstacle's
      bool at_a_step = false;
      const auto boxes = ff::planner::ego_boxes(poses);
      for (std::size_t i = 0; i < boxes.size() && !at_a_step; ++i)
        for (const auto& o : s.predictions)
          if (const auto& st = o.states[i])
            at_a_step |= ff::planner::intersects(boxes[i], ff::planner::oriented_box(st->position, std::cos(st->orientation),
                                                                                     std::sin(st->orientation), 0.5 * o.length,
                                                                                     0.5 * o.width));
      between_steps += !at_a_step;
    }
    EXPECT_GT(between_steps, 0u) << gained.size() << " gained hits";
  }
}

TEST(Funnel, PicksTheCheapestCandidateThatPasses) {
  FunnelScene s(3, ff::test::kReference);
  const PredictedWorld p(s);
  const auto& checker = p.checker;
  const auto& road = p.road;
  const auto r = s.run(p.world, s.fs);
  ASSERT_EQ(r.outcome, ff::planner::FunnelOutcome::optimal);
  // Brute force: every feasible candidate in order, exact checks only.
  std::size_t rank = 0;
  for (std::uint32_t slot : s.order) {
    if (!s.batch.feasible[slot]) continue;
    ++rank;
    ff::soa::PointStates ps;
    ff::kernels::evaluate_states(s.batch, std::span(&slot, 1), s.w.path.view(), s.w.evaluation, ff::test::kReference, ps);
    if (checker.first_collision(s.poses(ps, 0)) || road.first_violation(s.poses(ps, 0))) continue;
    EXPECT_EQ(r.slot, slot);
    EXPECT_EQ(r.stats.checked, rank);
    break;
  }
  EXPECT_EQ(r.stats.rejected_collision + r.stats.rejected_road + 1, r.stats.checked);
  EXPECT_GT(r.stats.rejected_collision, 10u) << "the cheap candidates drive into the obstacles";
  ASSERT_EQ(r.states.size(), 1u);
  EXPECT_EQ(r.states.slot(0), r.slot);
  EXPECT_GT(r.states.value(Q::velocity, 0, 10), 0.0);
  // optimal_only changes nothing where a candidate passes.
  auto only = s.fs;
  only.optimal_only = true;
  const auto same = s.run(p.world, only);
  EXPECT_EQ(same.outcome, r.outcome);
  EXPECT_EQ(same.slot, r.slot);
  EXPECT_EQ(same.stats.checked, r.stats.checked);
}

TEST(Funnel, ARiskLimitRejectsTheRiskierCandidates) {
  FunnelScene s(3, ff::test::kReference);
  const PredictedWorld p(s);
  const auto free = s.run(p.world, s.fs);
  ASSERT_EQ(free.outcome, ff::planner::FunnelOutcome::optimal);
  ASSERT_GT(free.risk, 0.0) << "the cheapest collision-free candidate passes close to an obstacle";
  EXPECT_EQ(free.stats.rejected_risk, 0u);
  {
    // The risk by brute force: every point and every obstacle, no culling, point by point.
    ASSERT_EQ(free.states.size(), 1u);
    const auto& ps = free.states;
    const auto& pred = s.obstacles;
    double brute = 0.0;
    const double dt = s.w.evaluation.grid.dt;
    for (std::size_t i = 0; i < ps.points(); ++i)
      for (std::size_t k = 0; k < pred.obstacles; ++k) {
        const std::size_t j = pred.index(k, i);
        if (!pred.present[j]) continue;
        const double h = ps.value(Q::heading, 0, i), v = ps.value(Q::velocity, 0, i);
        const ff::kernels::scalar::ObstaclePoint<double> op{pred.x[j],      pred.y[j],      pred.cov_xx[j],
                                                            pred.cov_xy[j], pred.cov_yy[j], pred.inv_xx[j],
                                                            pred.inv_xy[j], pred.inv_yy[j], pred.reach[j]};
        const double prob = ff::kernels::scalar::collision_probability<double>(
            ps.value(Q::x, 0, i), ps.value(Q::y, 0, i), std::cos(h), std::sin(h), s.fs.ego_half_length,
            s.fs.ego_half_width, op);
        const bool before = i > 0 && pred.present[j - 1], after = i + 1 < ps.points() && pred.present[j + 1];
        const std::size_t a = before ? j - 1 : j, b = after ? j + 1 : j;
        const double span = dt * static_cast<double>(b - a);
        const ff::planner::Point2 vo = span > 0 ? ff::planner::Point2{(pred.x[b] - pred.x[a]) / span, (pred.y[b] - pred.y[a]) / span}
                                                : ff::planner::Point2{};
        const double harm = s.fs.harm.harm({v * std::cos(h), v * std::sin(h)}, h, vo, s.predictions[k].mass,
                                           s.predictions[k].vulnerable);
        ASSERT_LE(harm, 2.0) << "the funnel's early exit assumes harm <= 2";
        brute = std::max(brute, prob * harm);
      }
    EXPECT_EQ(free.risk, brute) << "the funnel's risk (culled, obstacle by obstacle) is the brute-force maximum";
  }
  auto limited = s.fs;
  limited.max_risk = 0.5 * free.risk;
  const auto r = s.run(p.world, limited);
  std::printf("risk %.3g unlimited; with max_risk %.3g: %s, risk %.3g, %zu rejected for risk\n", free.risk,
              limited.max_risk, std::string(ff::planner::outcome_name(r.outcome)).c_str(), r.risk, r.stats.rejected_risk);
  EXPECT_GE(r.stats.rejected_risk, 1u);
  EXPECT_EQ(r.stats.rejected_collision + r.stats.rejected_road + r.stats.rejected_risk + 1, r.stats.checked);
  if (r.outcome == ff::planner::FunnelOutcome::optimal) {
    EXPECT_NE(r.slot, free.slot);
    EXPECT_LE(r.risk, limited.max_risk);
    EXPECT_GE(s.batch.total_cost[r.slot], s.batch.total_cost[free.slot]) << "a costlier, safer candidate";
  }
  limited.max_risk = -1.0;
  EXPECT_THROW(s.run(p.world, limited), ff::InvalidInput);
}

/// Every candidate collides (a wall of parked cars across the road 6 m ahead: even the hardest braking reaches it): with predictions the least-risk
/// trajectory, without them the hardest braking at the current lateral offset.
TEST(Funnel, EmergencyTrajectoriesWhenEveryCandidateCollides) {
  FunnelScene s(0, ff::test::kReference);
  const std::size_t steps = s.w.evaluation.grid.points;
  std::vector<ff::planner::PredictedObstacle> wall;
  for (int k = 0; k < 5; ++k) {
    ff::planner::PredictedObstacle o;
    o.id = 50 + k, o.type = "parkedVehicle", o.length = 4.5, o.width = 2.2;
    ff::planner::type_properties(o.type, o.mass, o.vulnerable);
    const auto r = ff::kernels::scalar::sample_reference(s.w.path.view(), s.w.state.s + 6.0, true);
    for (std::size_t i = 0; i < steps; ++i) {
      ff::planner::PredictedState p;
      const double d = -4.4 + 2.2 * k;  // lateral positions covering d in [-5.5, 5.5]
      p.position = {r.x - d * r.sin_theta, r.y + d * r.cos_theta};
      p.orientation = r.theta + 1.5707963;
      p.cov_xx = p.cov_yy = 0.09;
      o.states.push_back(p);
    }
    wall.push_back(o);
  }
  const auto checker = ff::planner::CollisionChecker::from_predictions(wall, steps);
  const auto wall_steps = ff::planner::to_obstacle_steps(wall, steps);
  {
    const ff::planner::FunnelWorld world{&checker, nullptr, &wall_steps, &wall};
    const auto r = s.run(world, s.fs);
    ASSERT_EQ(r.outcome, ff::planner::FunnelOutcome::emergency_risk);
    EXPECT_EQ(r.stats.rejected_collision, r.stats.feasible);
    EXPECT_GT(r.risk, 0.0);
    EXPECT_LT(r.states.value(Q::velocity, 0, steps - 1), s.w.state.s_dot) << "the least risky one brakes";
    // optimal_only: the same walk, no emergency choice (the closed loop's finer level behind an emergency
    // trajectory, its continuation and braking batches keep only an optimal one).
    auto only = s.fs;
    only.optimal_only = true;
    const auto skipped = s.run(world, only);
    EXPECT_EQ(skipped.outcome, ff::planner::FunnelOutcome::no_solution);
    EXPECT_EQ(skipped.slot, ff::soa::TrajectoryBatch::kPaddingSlot);
    EXPECT_EQ(skipped.states.size(), 0u);
    EXPECT_EQ(skipped.stats.checked, r.stats.checked);
    EXPECT_EQ(skipped.stats.rejected_collision, r.stats.rejected_collision);
    // The risk of any single candidate (a search limited to the first k in cost order) is not smaller.
    for (std::size_t k : {1u, 5u, 40u}) {
      auto limited = s.fs;
      limited.max_risk_candidates = k;
      const auto rk = s.run(world, limited);
      EXPECT_GE(rk.risk, r.risk);
    }
  }
  {
    // On a one-lane road (the middle lane, |d| <= 1.75 m) two oncoming cars side by side fill it (|d| <= 1.5 m,
    // closing from 34 m at 10 m/s): every candidate that stays on the road collides, braking or not; some that
    // leave it pass the cars unhurt. Without the road such a one is optimal; with it, the emergency trajectory is
    // the least risky one that stays on the road (the risk counts obstacles only: before, it was a zero-risk one
    // that leaves the road).
    auto one_lane = ff::planner::reference_road(s.w);
    one_lane.lanelets = {one_lane.lanelets[1]};
    one_lane.lanelets[0].adjacent_left.reset(), one_lane.lanelets[0].adjacent_right.reset();
    const auto road = ff::planner::RoadBoundary::from_scenario(one_lane);
    std::vector<ff::planner::PredictedObstacle> pair;
    for (const double d : {-0.5, 0.5}) {
      ff::planner::PredictedObstacle o;
      o.id = 70 + static_cast<int>(pair.size()), o.type = "car", o.length = 4.5, o.width = 2.0;
      ff::planner::type_properties(o.type, o.mass, o.vulnerable);
      for (std::size_t i = 0; i < steps; ++i) {
        const double along = s.w.state.s + 34.0 - 10.0 * s.w.evaluation.grid.dt * static_cast<double>(i);
        const auto r = ff::kernels::scalar::sample_reference(s.w.path.view(), along, true);
        ff::planner::PredictedState p;
        p.position = {r.x - d * r.sin_theta, r.y + d * r.cos_theta};
        p.orientation = r.theta + 3.14159265;
        p.cov_xx = p.cov_yy = 0.09;
        o.states.push_back(p);
      }
      pair.push_back(o);
    }
    const auto pair_checker = ff::planner::CollisionChecker::from_predictions(pair, steps);
    const auto pair_steps = ff::planner::to_obstacle_steps(pair, steps);
    const auto free = s.run({&pair_checker, nullptr, &pair_steps, &pair}, s.fs);
    ASSERT_EQ(free.outcome, ff::planner::FunnelOutcome::optimal);
    ASSERT_TRUE(road.first_violation(s.poses(free.states, 0)).has_value()) << "the way past the cars leaves the road";
    const auto kept = s.run({&pair_checker, &road, &pair_steps, &pair}, s.fs);
    ASSERT_EQ(kept.outcome, ff::planner::FunnelOutcome::emergency_risk);
    EXPECT_FALSE(road.first_violation(s.poses(kept.states, 0)).has_value());
    EXPECT_GT(kept.risk, 0.0);
    // Against a brute force (the search orders its road and risk tests by what rejected the last candidate and
    // stops each risk at the best so far): every feasible candidate's whole risk from a funnel over it alone and
    // its road verdict; the least risky on-road one, the first in cost order among equals.
    const ff::planner::FunnelWorld with_road{&pair_checker, &road, &pair_steps, &pair};
    std::uint32_t want = ff::soa::TrajectoryBatch::kPaddingSlot;
    double want_risk = std::numeric_limits<double>::infinity();
    bool want_off = true;
    std::size_t on_road = 0, off_road = 0;
    for (const std::uint32_t slot : s.order) {
      if (!s.batch.feasible[slot]) continue;
      const auto one = ff::planner::run_funnel(s.batch, std::span(&slot, 1), s.w.path.view(), s.w.evaluation,
                                               ff::test::kReference, with_road, s.fs);
      ASSERT_EQ(one.outcome, ff::planner::FunnelOutcome::emergency_risk) << "slot " << slot;
      const bool off = road.first_violation(s.poses(one.states, 0)).has_value();
      ++(off ? off_road : on_road);
      if ((!off && want_off) || (off == want_off && one.risk < want_risk)) want = slot, want_risk = one.risk, want_off = off;
    }
    EXPECT_GT(on_road, 10u);
    EXPECT_GT(off_road, 10u);
    EXPECT_EQ(kept.slot, want);
    EXPECT_EQ(kept.risk, want_risk);
  }
  {
    const ff::planner::FunnelWorld world{&checker, nullptr, nullptr, nullptr};
    const auto r = s.run(world, s.fs);
    ASSERT_EQ(r.outcome, ff::planner::FunnelOutcome::emergency_stopping);
    // Among the feasible candidates: the lateral end offset nearest to d0, then the shortest distance travelled.
    double best_offset = 1e9, best_s1 = 1e9;
    for (std::uint32_t slot : s.order) {
      if (!s.batch.feasible[slot]) continue;
      const double off = std::abs(s.batch.lateral_end(slot)[0] - s.w.state.d);
      const double s1 = s.batch.group_s1[s.batch.slot_group[slot]];
      if (off < best_offset - 1e-9 || (std::abs(off - best_offset) <= 1e-9 && s1 < best_s1)) best_offset = off, best_s1 = s1;
    }
    EXPECT_NEAR(std::abs(s.batch.lateral_end(r.slot)[0] - s.w.state.d), best_offset, 1e-9);
    EXPECT_NEAR(s.batch.group_s1[s.batch.slot_group[r.slot]], best_s1, 1e-9);
  }
}

TEST(Funnel, LeastInfeasibleIsAnOption) {
  FunnelScene s(0, ff::test::kReference);
  auto settings = s.w.evaluation;
  settings.limits.a_max = 1e-3;  // nothing can accelerate or brake: nothing feasible
  settings.limits.kappa_max = 1e-6;
  ff::kernels::evaluate(s.batch, s.w.path.view(), settings, ff::test::kReference);
  ff::kernels::order_trajectories(s.batch, s.order);
  const ff::planner::FunnelWorld world{};
  auto r = ff::planner::run_funnel(s.batch, s.order, s.w.path.view(), settings, ff::test::kReference, world, s.fs);
  EXPECT_EQ(r.stats.feasible, 0u);
  EXPECT_EQ(r.outcome, ff::planner::FunnelOutcome::no_solution);
  EXPECT_EQ(r.states.size(), 0u);
  s.fs.least_infeasible_fallback = true;
  r = ff::planner::run_funnel(s.batch, s.order, s.w.path.view(), settings, ff::test::kReference, world, s.fs);
  ASSERT_EQ(r.outcome, ff::planner::FunnelOutcome::least_infeasible);
  auto first_violation = [&](std::uint32_t slot) {
    int f = 1 << 20;
    for (std::size_t c = 0; c < ff::soa::kNumChecks; ++c)
      if (s.batch.first_violation[c][slot] >= 0) f = std::min<int>(f, s.batch.first_violation[c][slot]);
    return f;
  };
  for (std::uint32_t slot : s.order) EXPECT_LE(first_violation(slot), first_violation(r.slot));
}

TEST(Funnel, IgnoringTheKinematicsWalksInfeasibleCandidatesInTheGivenOrder) {
  // Nothing is feasible (as above): without ignore_kinematics the walk has no candidate; with it the first
  // candidate of the order that passes the (here absent) safety checks is chosen, feasible or not, optimal.
  FunnelScene s(0, ff::test::kReference);
  auto settings = s.w.evaluation;
  settings.limits.a_max = 1e-3;
  settings.limits.kappa_max = 1e-6;
  ff::kernels::evaluate(s.batch, s.w.path.view(), settings, ff::test::kReference);
  ff::kernels::order_trajectories(s.batch, s.order);
  const ff::planner::FunnelWorld world{};
  s.fs.optimal_only = true;
  auto r = ff::planner::run_funnel(s.batch, s.order, s.w.path.view(), settings, ff::test::kReference, world, s.fs);
  EXPECT_EQ(r.outcome, ff::planner::FunnelOutcome::no_solution);
  s.fs.ignore_kinematics = true;
  const std::vector<std::uint32_t> reversed(s.order.rbegin(), s.order.rend());
  r = ff::planner::run_funnel(s.batch, reversed, s.w.path.view(), settings, ff::test::kReference, world, s.fs);
  ASSERT_EQ(r.outcome, ff::planner::FunnelOutcome::optimal);
  EXPECT_EQ(r.slot, reversed.front());
  EXPECT_FALSE(s.batch.feasible[r.slot]);
  EXPECT_EQ(r.stats.feasible, reversed.size());  // every candidate counted as walked
}

TEST(Funnel, RejectsBadInput) {
  FunnelScene s(3, ff::test::kReference);
  std::vector<std::uint32_t> bad{static_cast<std::uint32_t>(s.batch.slot_size() + 5)};
  EXPECT_THROW(ff::planner::run_funnel(s.batch, bad, s.w.path.view(), s.w.evaluation, ff::test::kReference, {}, s.fs),
               ff::InvalidInput);
  const ff::planner::FunnelWorld no_obstacle_info{nullptr, nullptr, &s.obstacles, nullptr};
  EXPECT_THROW(ff::planner::run_funnel(s.batch, s.order, s.w.path.view(), s.w.evaluation, ff::test::kReference,
                                       no_obstacle_info, s.fs),
               ff::InvalidInput);
}

TEST(Prediction, ScenarioGroundTruthAndValidation) {
  ff::planner::UncertaintyModel u;
  ff::planner::State st;
  st.time_step = 0, st.position = {0, 0}, st.orientation = 0.0, st.velocity = 10.0, st.yaw_rate = 0.1;
  const auto ctrv = ff::planner::constant_turn_rate(st, 0, 31, 0.1, u);
  ASSERT_TRUE(ctrv[30].has_value());
  // 3 s on a circle of radius 100 m: the exact position.
  EXPECT_NEAR(ctrv[30]->position.x, 100.0 * std::sin(0.3), 1e-9);
  EXPECT_NEAR(ctrv[30]->position.y, 100.0 * (1 - std::cos(0.3)), 1e-9);
  EXPECT_NEAR(ctrv[30]->orientation, 0.3, 1e-12);
  // The covariance grows along the heading: sigma = 0.3 + 0.5 t.
  const double sl = 0.3 + 0.5 * 3.0, sw = 0.5 * sl, c = std::cos(0.3), s = std::sin(0.3);
  EXPECT_NEAR(ctrv[30]->cov_xx, c * c * sl * sl + s * s * sw * sw, 1e-12);
  std::vector<ff::planner::PredictedObstacle> obs(1);
  obs[0].id = 77;
  obs[0].states = ctrv;
  obs[0].states[4]->cov_xy = 50.0;  // not positive definite
  try {
    ff::planner::to_obstacle_steps(obs, 31);
    FAIL() << "accepted a covariance that is not positive definite";
  } catch (const ff::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("obstacle 77 at step 4"), std::string::npos) << e.what();
  }
}

}  // namespace

namespace {

/// Every shared scenario: the predictions of its obstacles from step 0 over the 31-point horizon are valid for the
/// kernels, the ground-truth collision checker builds, and the planning problem's initial state (the ego at rest
/// in the scenario, which CommonRoad guarantees collision-free) does not collide at step 0.
TEST(PredictionSweep, SharedScenariosGiveValidPredictionsAndCheckers) {
  if (!ff::test::have_shared_scenarios()) GTEST_SKIP() << "no shared scenarios at " << FASTFRENET_SHARED_SCENARIOS;
  std::size_t scenarios = 0, predicted = 0, initial_free = 0, problems = 0;
  // The known exceptions, each seen and named (docs/evaluation.md: scenario-side starts): six files list a copy of
  // the ego among their obstacles, the two TestReadingAll parser files and one S-2 file start on an obstacle.
  const std::set<std::string> known = {
      "OSC_PedestrianCollision-1_1_T-1.xml #34 / 34", "ZAM_Urban-3_3_Repair.xml #11 / 8", "DEU_Crit-1_1_T-1.xml #8 / 9",
      "DEU_TestRightBeforeLeft-1_1_S-2.xml #1 / 42", "ZAM_Augmentation-1_1_S-3.xml #1 / 42",
      "test_reading_all.xml #1000 / 3", "USA_Lanker-1_1_S-2.xml #1215 / 42", "ZAM_TestTurnLeft-2_1_S-2.xml #1 / 42",
      "ZAM_TestReadingAll-1_1_T-1.xml #1000 / 3"};
  std::set<std::string> overlapping;
  ff::test::for_each_shared_scenario([&](const std::string& name, const ff::planner::Scenario& s) {
    SCOPED_TRACE(name);
    ++scenarios;
    const auto preds = ff::planner::predict_from_scenario(s, 0, 31);
    predicted += preds.size();
    EXPECT_NO_THROW(ff::planner::to_obstacle_steps(preds, 31));
    const auto checker = ff::planner::CollisionChecker::from_scenario(s, 0, 1);
    for (const auto& p : s.planning_problems) {
      ++problems;
      const std::vector<double> x{p.initial.position.x}, y{p.initial.position.y}, h{p.initial.orientation};
      const auto hit = checker.first_collision({x, y, h, 0.5 * 4.508, 0.5 * 1.61});
      initial_free += !hit.has_value();
      if (hit) overlapping.insert(name + " #" + std::to_string(p.id) + " / " + std::to_string(hit->obstacle));
    }
  });
  std::printf("prediction sweep: %zu scenarios, %zu obstacles predicted, %zu of %zu initial states collision-free\n",
              scenarios, predicted, initial_free, problems);
  EXPECT_GT(scenarios, 290u);
  EXPECT_EQ(overlapping, known) << "initial states that overlap an obstacle (file #problem / obstacle)";
  EXPECT_EQ(initial_free + known.size(), problems);
}

}  // namespace
