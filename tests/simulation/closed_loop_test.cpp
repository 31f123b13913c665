// Closed-loop planning on scenarios written for the tests: the run ends with the status CommonRoad's semantics give.

#include "fastfrenet/simulation/closed_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/evaluate.hpp"
#include "fixtures/road.hpp"
#include "fixtures/scenario.hpp"
#include "fixtures/shared_scenarios.hpp"

namespace ff = fastfrenet;
using ff::planner::GoalState;

namespace {

TEST(ClosedLoop, ReachesTheGoalOfTheTestScenario) {
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  const auto cfg = ff::planner::PlannerConfig::defaults();
  const auto r = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  std::printf("status %s (%s) after %zu cycles, final step %d, x = %.2f, v = %.2f\n",
              std::string(ff::planner::status_name(r.status)).c_str(), r.message.c_str(), r.cycles.size(),
              r.final_step, r.ego.back().position.x, r.ego.back().velocity);
  EXPECT_EQ(r.status, ff::planner::AgentStatus::goal_reached)
      << ff::planner::status_name(r.status) << ": " << r.message;
  ASSERT_EQ(r.ego.size(), r.cycles.size() + 1);
  // The states are consecutive steps of a drivable motion.
  for (std::size_t i = 1; i < r.ego.size(); ++i) {
    EXPECT_EQ(r.ego[i].time_step, r.ego[i - 1].time_step + 1);
    const double ds = std::hypot(r.ego[i].position.x - r.ego[i - 1].position.x, r.ego[i].position.y - r.ego[i - 1].position.y);
    EXPECT_NEAR(ds, 0.05 * (r.ego[i].velocity + r.ego[i - 1].velocity), 0.05) << "step " << i;
  }
  for (const auto& c : r.cycles) EXPECT_EQ(c.outcome, ff::planner::FunnelOutcome::optimal) << "step " << c.step;
}

TEST(ClosedLoop, ALargeTimeLimitFactorTimesALateGoalDoesNotOverflow) {
  // Issue 18: time_limit_factor 100 x a goal step of 1e9 overflowed int and ended the run at step 0. The limit is
  // then max_steps after the start: the run reaches the goal region (before its window: not in time).
  auto s = ff::planner::read_commonroad(ff::test::kScenario);
  s.planning_problems.front().goals.front().time_step->hi = 1e9;
  auto cfg = ff::planner::PlannerConfig::defaults();
  cfg.time_limit_factor = 100.0;
  cfg.max_steps = 300;
  const auto r = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  EXPECT_GT(r.final_step, 10) << ff::planner::status_name(r.status) << ": " << r.message;
  EXPECT_NE(r.status, ff::planner::AgentStatus::time_limit) << r.message;
}

TEST(ClosedLoop, ReplansTheRouteAfterLeavingIt) {
  // A car stands in the ego's lane (lanelet 1) and the left lane is free (the parked car there is removed): the ego
  // passes on lanelet 2, off its route, which is planned anew from there (2, then back to 1 and the goal's 3).
  auto s = ff::planner::read_commonroad(ff::test::kScenario);
  std::erase_if(s.obstacles, [](const auto& o) { return o.id == 20 || o.id == 21; });
  auto blocker = s.obstacles.front();  // reuse a valid obstacle record
  blocker.id = 90;
  blocker.role = ff::planner::Obstacle::Role::static_obstacle;
  blocker.type = "parkedVehicle";
  ff::planner::Shape box;
  box.kind = ff::planner::Shape::Kind::rectangle, box.length = 4.5, box.width = 1.8;
  blocker.shape = {box};
  blocker.initial = ff::planner::State{};
  blocker.initial->position = {22.0, 1.75};
  blocker.prediction = ff::planner::Obstacle::Prediction::none;
  blocker.trajectory.clear();
  blocker.occupancies.clear();
  s.obstacles.push_back(blocker);
  auto cfg = ff::planner::PlannerConfig::defaults();
  cfg.evaluation.weights[ff::soa::CostTerm::distance_to_reference] = 0.5;  // let it pass instead of stopping
  const auto r = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  double max_y = 0.0;
  for (const auto& st : r.ego) max_y = std::max(max_y, st.position.y);
  std::printf("status %s (%s), route re-planned %d times, max y %.2f\n", std::string(ff::planner::status_name(r.status)).c_str(),
              r.message.c_str(), r.route_replans, max_y);
  EXPECT_EQ(r.status, ff::planner::AgentStatus::goal_reached)
      << ff::planner::status_name(r.status) << ": " << r.message;
  EXPECT_GT(max_y, 3.5) << "passed in the left lane";
  EXPECT_GE(r.route_replans, 1);
}

/// A two-lane road of three 30 m + 30 m + 90 m sections (lanes A: 1, 2, 3 at y = 1.75; B: 11, 12, 13 at y = 5.25,
/// same direction), a car at 5 m/s in lane A 30 m ahead of the ego (10 m/s), the goal: the last section of either
/// lane.
/// A scenario of the shared set (the tests that read one skip without ../shared).
ff::planner::Scenario shared_scenario(const std::string& file) {
  return ff::planner::read_commonroad_file(std::string(FASTFRENET_SHARED_SCENARIOS) + "/" + file);
}

/// Prints a run's end (and how many of its cycles `what` names, if any): the shared-set tests report what they saw.
void print_run(const char* name, const ff::planner::SimulationResult& r, int cycles = -1, const char* what = "") {
  std::printf("%s: %s (%s)", name, std::string(ff::planner::status_name(r.status)).c_str(), r.message.c_str());
  if (cycles >= 0) std::printf(", %d %s", cycles, what);
  std::printf("\n");
}

ff::planner::Scenario two_lane_road() {
  ff::planner::Scenario s;
  s.dt = 0.1;
  const std::vector<double> x{0.0, 30.0, 60.0, 150.0};
  for (int lane = 0; lane < 2; ++lane)
    for (ff::planner::Lanelet& l : ff::test::straight_lane(10 * lane + 1, x, 3.5 * lane)) {
      if (lane == 0) l.adjacent_left = ff::planner::Lanelet::Neighbour{l.id + 10, true};
      else l.adjacent_right = ff::planner::Lanelet::Neighbour{l.id - 10, true};
      s.lanelets.push_back(l);
    }
  s.obstacles = {ff::test::recorded_car(50, 35.0, 1.75, 5.0, 300)};
  ff::planner::PlanningProblem p;
  p.id = 1;
  p.initial.position = {5.0, 1.75}, p.initial.velocity = 10.0;
  p.goals.resize(1);
  p.goals[0].lanelets = {3, 13};
  p.goals[0].time_step = ff::planner::Interval{0, 200};
  s.planning_problems = {p};
  return s;
}

/// two_lane_road() with the ego at `speed`, a car standing in its lane (lane A) with its centre at x = `blocker_x`
/// and another driving beside the ego in lane B at the same speed, from the same x: the ego cannot change lanes.
ff::planner::Scenario blocked_lane(double blocker_x, double speed) {
  auto s = two_lane_road();
  auto blocker = s.obstacles.front();
  blocker.id = 51, blocker.role = ff::planner::Obstacle::Role::static_obstacle;
  blocker.prediction = ff::planner::Obstacle::Prediction::none, blocker.trajectory.clear();
  blocker.initial->position = {blocker_x, 1.75}, blocker.initial->velocity = 0.0;
  auto beside = s.obstacles.front();
  beside.id = 52;
  beside.initial->position = {5.0, 5.25}, beside.initial->velocity = speed;
  for (auto& st : beside.trajectory) st.position = {5.0 + s.dt * speed * st.time_step, 5.25}, st.velocity = speed;
  s.obstacles = {blocker, beside};
  s.planning_problems.front().initial.velocity = speed;
  return s;
}

TEST(ClosedLoop, ASpeedLimitOnOneLaneletIsNotTheWholeRoutesCruiseSpeed) {
  // Only lanelet 1 (x in [0, 30]) is signed, at 5 m/s; lanelets 2 and 3 are not. The cruise speed was the route's
  // highest limit, so the ego drove the whole route at 5 m/s (DEU_Lohmar-38_1: a 10 km/h sign on one lanelet, a
  // goal 200 m away, time limit). It keeps the limit on lanelet 1 and the default speed after it.
  auto s = two_lane_road();
  s.obstacles.clear();
  for (auto& l : s.lanelets)
    if (l.id == 1) l.speed_limit = 5.0;
  const auto cfg = ff::planner::PlannerConfig::defaults();
  const auto r = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  EXPECT_EQ(r.status, ff::planner::AgentStatus::goal_reached) << r.message;
  double on_limit = 0.0, after = 0.0;
  for (const auto& c : r.cycles) {
    const double x = r.ego[static_cast<std::size_t>(c.step)].position.x;
    if (x < 25.0) on_limit = std::max(on_limit, c.target_speed);
    if (x > 45.0) after = std::max(after, c.target_speed);
  }
  EXPECT_LE(on_limit, 5.0 + 1e-9);
  EXPECT_NEAR(after, cfg.default_speed, 1e-9);
  double v_after = 0.0;
  for (const auto& st : r.ego)
    if (st.position.x > 45.0) v_after = std::max(v_after, st.velocity);
  EXPECT_GT(v_after, 8.0);
}

TEST(ClosedLoop, APermanentRedLightIsNeverPassed) {
  // Issue 18: a permanently red light was driven through at 13 m/s and the run counted as success. Stop lines at
  // x = 60 on both lanes (the ends of lanelets 2 and 12), the goal beyond them: from 0, 10 and 20 m/s the ego stops
  // with its front before the line and the run ends at the time limit; no cycle says the light was passed.
  auto s = two_lane_road();
  s.obstacles.clear();
  ff::planner::TrafficLight light;
  light.id = 300;
  light.cycle = {{.duration = 1000, .color = ff::planner::TrafficLight::Color::red}};
  s.traffic_lights = {light};
  for (auto& l : s.lanelets)
    if (l.id == 2 || l.id == 12) l.traffic_lights = {300};
  auto cfg = ff::planner::PlannerConfig::defaults();
  cfg.max_steps = 150;
  for (const double v0 : {0.0, 10.0, 20.0}) {
    auto problem = s.planning_problems.front();
    problem.initial.velocity = v0;
    const auto r = ff::planner::simulate(s, problem, cfg);
    double front = -1e9;
    for (const auto& st : r.ego) front = std::max(front, st.position.x + 0.5 * cfg.vehicle.length);
    EXPECT_EQ(r.status, ff::planner::AgentStatus::time_limit) << "v0 " << v0 << ": " << r.message;
    EXPECT_LT(front, 60.0) << "v0 " << v0;
    EXPECT_GT(front, 50.0) << "v0 " << v0 << ": it drove up to the line";
    for (const auto& c : r.cycles) EXPECT_NE(c.speed_reason, ff::planner::SpeedReason::red_light_passed);
    std::printf("red light, v0 %.0f m/s: front bumper at most %.2f m (line at 60)\n", v0, front);
  }
}

TEST(ClosedLoop, StopsBeforeTheMapsEndToMeetATimeOnlyGoal) {
  // A goal with only a time step (USA_US101-24_2 / -26_2): the ego must still be on the road then, and the map
  // ends before it gets there. Braking for the route's end by the target speed alone reached the end at 11 m/s
  // (the cheapest candidates brake gently at first, each cycle again); behind the wall at the end it stops with its
  // front before x = 150 and the run ends at the goal's step.
  auto s = two_lane_road();
  s.obstacles.clear();
  auto& goal = s.planning_problems.front().goals.front();
  goal.lanelets.clear();
  goal.time_step = ff::planner::Interval{120, 120};
  const auto cfg = ff::planner::PlannerConfig::defaults();
  for (const double v0 : {14.0, 20.0}) {
    auto problem = s.planning_problems.front();
    problem.initial.velocity = v0;
    const auto r = ff::planner::simulate(s, problem, cfg);
    double front = -1e9;
    for (const auto& st : r.ego) front = std::max(front, st.position.x + 0.5 * cfg.vehicle.length);
    std::printf("time-only goal, v0 %.0f m/s: %s at step %d, front bumper at most %.2f m (map end at 150)\n", v0,
                std::string(ff::planner::status_name(r.status)).c_str(), r.final_step, front);
    EXPECT_EQ(r.status, ff::planner::AgentStatus::goal_reached) << "v0 " << v0 << ": " << r.message;
    EXPECT_EQ(r.final_step, 120) << "v0 " << v0;
    EXPECT_LT(front, 150.0) << "v0 " << v0;
    EXPECT_GT(front, 140.0) << "v0 " << v0 << ": it drove up to the end";
  }
}

TEST(ClosedLoop, TakesTheCandidateThatMeetsTheGoalWhereTheCheapestDoesNot) {
  // A goal box across both lanes whose orientation interval (0.05 to 0.25 rad to the right) only a vehicle moving
  // right meets (USA_Lanker-2_1: a recorded lane change inside the goal box). The cost prefers driving straight
  // on in the left lane, so without prefer_goal_reaching the ego passes the box heading along the lane.
  auto s = two_lane_road();
  s.obstacles.clear();
  auto& problem = s.planning_problems.front();
  problem.initial.position = {5.0, 5.25};
  GoalState& goal = problem.goals.front();
  goal.lanelets.clear();
  ff::planner::Shape box;
  box.kind = ff::planner::Shape::Kind::rectangle, box.length = 20.0, box.width = 7.0, box.center = {100.0, 3.5};
  goal.position = {box};
  goal.orientation = ff::planner::Interval{-0.25, -0.05};
  auto cfg = ff::planner::PlannerConfig::defaults();
  const auto r = ff::planner::simulate(s, problem, cfg);
  std::printf("goal box heading right: %s (%s)\n", std::string(ff::planner::status_name(r.status)).c_str(), r.message.c_str());
  EXPECT_EQ(r.status, ff::planner::AgentStatus::goal_reached) << ff::planner::status_name(r.status) << ": " << r.message;
  EXPECT_LT(r.ego.back().orientation, -0.05);
  cfg.prefer_goal_reaching = false;
  const auto plain = ff::planner::simulate(s, problem, cfg);
  std::printf("without prefer_goal_reaching: %s (%s)\n", std::string(ff::planner::status_name(plain.status)).c_str(),
              plain.message.c_str());
  EXPECT_NE(plain.status, ff::planner::AgentStatus::goal_reached);
}

TEST(ClosedLoop, ASafeInfeasibleCandidateBeatsAnEmergencyChoiceThatLeavesTheRoad) {
  // GRC_Perama-4_3 (shared set): 8.3 m/s into a junction turn whose curvature rate no sampled candidate meets,
  // every feasible one colliding with the car ahead in the turn; the goal is only a time (step 33). The least
  // risky feasible candidate left the road at step 5; a safe candidate that breaks the curvature-rate check,
  // driven as far as the KS model's steering allows and planned again each step, keeps the ego on the road.
  if (!ff::test::have_shared_scenarios()) GTEST_SKIP() << "no shared scenarios at " << FASTFRENET_SHARED_SCENARIOS;
  const auto s = shared_scenario("GRC_Perama-4_3_T-1.xml");
  auto cfg = ff::planner::PlannerConfig::defaults();
  const auto r = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  int relaxed = 0;
  for (const auto& c : r.cycles) relaxed += c.kinematics_relaxed;
  print_run("GRC_Perama-4_3", r, relaxed, "cycles with a safe infeasible choice");
  EXPECT_EQ(r.status, ff::planner::AgentStatus::goal_reached) << r.message;
  EXPECT_GT(relaxed, 0);
  cfg.safe_infeasible_fallback = false;
  const auto without = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  EXPECT_EQ(without.status, ff::planner::AgentStatus::off_road) << without.message;
  for (const auto& c : without.cycles) EXPECT_FALSE(c.kinematics_relaxed);
}

TEST(ClosedLoop, TurnsIntoAGoalBoxFasterThanTheSampledPolynomialsWhereTheSteeringRateAllows) {
  // USA_Lanker-1_8 (shared set): a goal box 7 m ahead at steps 11..15, turned 0.35..0.53 rad left of the initial
  // heading, with at least 4.2 m/s. No feasible candidate meets it (their curvature ramps are too slow, or
  // too fast at once: 700 of 880 break the curvature-rate check); one that asks for more than the steering rate
  // at its start only does, and the KS vehicle steering at its limit towards it arrives at step 15. Without the
  // relaxed search the ego passes the box turned too little and is in it only after the window.
  if (!ff::test::have_shared_scenarios()) GTEST_SKIP() << "no shared scenarios at " << FASTFRENET_SHARED_SCENARIOS;
  const auto s = shared_scenario("USA_Lanker-1_8_T-1.xml");
  auto cfg = ff::planner::PlannerConfig::defaults();
  const auto r = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  int relaxed = 0;
  for (const auto& c : r.cycles) relaxed += c.goal_reaching && c.kinematics_relaxed;
  print_run("USA_Lanker-1_8", r, relaxed, "relaxed goal-reaching cycles");
  EXPECT_EQ(r.status, ff::planner::AgentStatus::goal_reached) << r.message;
  EXPECT_GT(relaxed, 0);
  cfg.relaxed_goal_reaching = false;
  const auto without = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  EXPECT_EQ(without.status, ff::planner::AgentStatus::goal_reached_out_of_time) << without.message;
}

TEST(ClosedLoop, MeetsAOneStepGoalWindowThatATrackedVehicleAStepBehindThePlanMeetsToo) {
  // USA_Lanker-2_23 (shared set): a lanelet goal at step 80 only. The cheapest candidates that meet it enter the
  // lanelet exactly at step 80; the KS-tracked vehicle arrived a step after such plans (in the lanelet at step 81:
  // late). Preferring candidates that a vehicle a step behind the plan would follow into the goal too (already in
  // the lanelet at step 79) meets the window.
  if (!ff::test::have_shared_scenarios()) GTEST_SKIP() << "no shared scenarios at " << FASTFRENET_SHARED_SCENARIOS;
  const auto s = shared_scenario("USA_Lanker-2_23_T-1.xml");
  const auto r = ff::planner::simulate(s, s.planning_problems.front(), ff::planner::PlannerConfig::defaults());
  print_run("USA_Lanker-2_23", r);
  EXPECT_EQ(r.status, ff::planner::AgentStatus::goal_reached) << r.message;
  EXPECT_EQ(r.ego.back().time_step, 80);
}

TEST(ClosedLoop, ChoosesTheCandidateRouteInTheFreeLaneBehindASlowerCar) {
  // Without the behaviour planner's overtaking (so the slower car is followed), the lane choice takes the
  // candidate route that changes to lane B (1, 11, 12, 13) and passes; with one candidate the ego stays behind.
  const auto s = two_lane_road();
  auto cfg = ff::planner::PlannerConfig::defaults();
  cfg.behavior.overtake = false;
  const auto r = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  EXPECT_TRUE(r.status == ff::planner::AgentStatus::goal_reached) << ff::planner::status_name(r.status) << ": " << r.message;
  EXPECT_GE(r.route_switches, 1);
  EXPECT_GT(r.ego.back().position.y, 3.5);  // in lane B
  auto single = cfg;
  single.route_candidates = 1;
  // The route choice alone: the goal's lanelets include lane B's, so near the goal prefer_goal_reaching would
  // also take a late swerve into lane B (step 55 instead of 45 with the lane choice).
  single.prefer_goal_reaching = false;
  const auto behind = ff::planner::simulate(s, s.planning_problems.front(), single);
  EXPECT_EQ(behind.route_switches, 0);
  EXPECT_LT(behind.ego.back().position.y, 3.5);  // stayed in lane A, behind the car
  EXPECT_GT(behind.final_step, r.final_step + 20) << "passing arrives earlier";
  std::printf("lane choice: %d switch(es), goal at step %d in lane B; one candidate: step %d (%s) behind the car\n",
              r.route_switches, r.final_step, behind.final_step, std::string(ff::planner::status_name(behind.status)).c_str());
}

TEST(ClosedLoop, SamplesTheFinerLevelOnlyWhenNothingPassesTheFunnel) {
  // The two-lane road with a car standing in the ego's lane 11.5 m (bumper to bumper) ahead of it (10 m/s) and
  // another driving beside it at its speed: the ego cannot change lanes and must stop (about 4.3 m/s^2; without
  // FunnelSettings::collision_margin the planner stopped at the bumper, braked too late and hit it).
  // The cycles that find no collision-free trajectory at level 2 sample level 3 as well (and none other does);
  // the ego stops short of the car, then passes it once the lane beside is free and reaches the goal.
  const auto s = blocked_lane(21.0, 10.0);
  auto cfg = ff::planner::PlannerConfig::defaults();
  ASSERT_EQ(cfg.fallback_level, 3);
  const auto r = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  EXPECT_EQ(r.status, ff::planner::AgentStatus::goal_reached) << r.message;
  std::size_t finer = 0;
  for (const auto& c : r.cycles) {
    if (!c.finer_sampling) {
      EXPECT_EQ(c.outcome, ff::planner::FunnelOutcome::optimal) << "step " << c.step;
    } else {  // the record counts the batch that was kept: level 2's 800 or level 3's 3564 trajectories
      EXPECT_TRUE(c.trajectories == 800u || c.trajectories == 3564u) << c.trajectories;
    }
    finer += c.finer_sampling;
  }
  EXPECT_GT(finer, 0u);
  cfg.fallback_level = -1;
  for (const auto& c : ff::planner::simulate(s, s.planning_problems.front(), cfg).cycles) EXPECT_FALSE(c.finer_sampling);
  cfg.fallback_level = 9;
  EXPECT_THROW(ff::planner::simulate(s, s.planning_problems.front(), cfg), ff::InvalidInput);
  std::printf("finer sampling in %zu of %zu cycles: %s (%s)\n", finer, r.cycles.size(),
              std::string(ff::planner::status_name(r.status)).c_str(), r.message.c_str());
}

TEST(ClosedLoop, KeepsTheFinerLevelsTrajectoryWhereOnlyItIsCollisionFree) {
  // The same road at 8 m/s, the standing car 12 m (bumper to bumper) ahead, the car beside at the ego's speed: in
  // the cycle where the coarse grid has no collision-free trajectory (an emergency one only) the finer grid has
  // one, and the cycle keeps level 3's batch (3564 trajectories) with an optimal outcome (found by a sweep of gaps
  // and speeds, 20-30 m at 7, 8, 9 m/s: 9 of 63 such cases, 20.5 and 21.5 m at 8 m/s among them; the 15 m gap of
  // before the road check's body heading model (session 14) has level 2's braking pass instead; most cycles that
  // sample level 3 find nothing better there and keep level 2's).
  const auto s = blocked_lane(21.5, 8.0);
  const auto& problem = s.planning_problems.front();
  for (const auto precision : {ff::kernels::Precision::float32, ff::kernels::Precision::float64}) {
    auto cfg = ff::planner::PlannerConfig::defaults();
    cfg.backend.precision = precision;
    const auto r = ff::planner::simulate(s, problem, cfg);
    EXPECT_EQ(r.status, ff::planner::AgentStatus::goal_reached) << r.message;
    std::size_t kept = 0;
    for (const auto& c : r.cycles) {
      if (!c.finer_sampling) continue;
      ASSERT_TRUE(c.trajectories == 800u || c.trajectories == 3564u) << c.trajectories;
      if (c.trajectories == 3564u) {
        ++kept;
        EXPECT_EQ(c.outcome, ff::planner::FunnelOutcome::optimal) << "step " << c.step << ": level 3 kept without gain";
      } else {
        EXPECT_NE(c.outcome, ff::planner::FunnelOutcome::optimal) << "step " << c.step;
      }
    }
    EXPECT_GE(kept, 1u) << (precision == ff::kernels::Precision::float32 ? "float" : "double");
  }
}

TEST(ClosedLoop, BrakesAtAConstantDecelerationWhereNoSampledStopIsShortEnough) {
  // The blocked lane with the standing car 8 m (bumper to bumper) ahead at 10 m/s: a constant 6.25 m/s^2 stops in
  // time, but every sampled stop starts at the current acceleration and none of them passes the funnel. Without
  // the constant-deceleration candidates (emergency_deceleration 0) the ego hits the car at step 11; with the
  // default 10 m/s^2 it brakes (the gentlest of 3, 6 and 10 m/s^2 that passes) and stands behind the car.
  // Not solved (measured with this build, gaps 7-11 m at 10 and 14 m/s): pulling out around the car from a
  // standstill a few metres behind it later ends in a collision (step 179 here; 42 and 52 at 9 and 10 m); at 7 m
  // and at 14 m/s no braking candidate passes in time (the first cycle, where they are not tried, is already too
  // late) and the ego hits the car as without them; at 11 m and 10 m/s the run without them passes the car and
  // reaches the goal, the one that brakes stands behind it until the time limit.
  const auto s = blocked_lane(5.0 + 4.5 + 8.0, 10.0);
  auto cfg = ff::planner::PlannerConfig::defaults();
  ASSERT_EQ(cfg.emergency_deceleration, 10.0);
  const auto with = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  std::size_t braked = 0;
  for (const auto& c : with.cycles) {
    if (c.emergency_braking > 0.0) {
      ++braked;
      EXPECT_EQ(c.outcome, ff::planner::FunnelOutcome::optimal) << "step " << c.step;
      EXPECT_TRUE(c.emergency_braking == 3.0 || c.emergency_braking == 6.0 || c.emergency_braking == 10.0)
          << c.emergency_braking;
    }
  }
  EXPECT_GE(braked, 1u);
  EXPECT_GT(with.final_step, 30) << with.message;  // no collision while braking and standing
  cfg.emergency_deceleration = 0.0;
  const auto without = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  EXPECT_EQ(without.status, ff::planner::AgentStatus::collision) << without.message;
  EXPECT_LE(without.final_step, 15) << without.message;
  for (const auto& c : without.cycles) EXPECT_EQ(c.emergency_braking, 0.0);
  cfg.emergency_deceleration = -1.0;
  EXPECT_THROW(ff::planner::simulate(s, s.planning_problems.front(), cfg), ff::InvalidInput);
}

TEST(ClosedLoop, ABatchStageReplacesTheKernelAndTheObstacleStage) {
  // A stage that does what the planner does by default (as the CUDA one must) gives the same run, state by state;
  // one that breaks the contract (no screen verdicts) is an error with a message, not a crash.
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  auto cfg = ff::planner::PlannerConfig::defaults();
  cfg.backend = {ff::kernels::Precision::float32, ff::kernels::Isa::scalar};
  const auto plain = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  int calls = 0;
  auto staged = cfg;
  staged.batch_stage = [&](ff::soa::TrajectoryBatch& batch, const ff::kernels::ReferencePathView& path,
                           const ff::kernels::EvaluationSettings& settings, const ff::kernels::ObstacleSteps& obstacles,
                           const ff::kernels::ObstacleCostSettings& os, const ff::kernels::CollisionScreenDisks& screen,
                           std::vector<ff::kernels::ScreenVerdict>& verdicts) {
    ++calls;
    ff::kernels::evaluate(batch, path, settings, cfg.backend);
    ff::kernels::evaluate_obstacle_costs(batch, path, settings, obstacles, os, cfg.backend, nullptr, &screen, &verdicts);
  };
  const auto r = ff::planner::simulate(s, s.planning_problems.front(), staged);
  EXPECT_EQ(r.status, plain.status);
  // One call per cycle, and one more per cycle that also sampled the finer level (prefer_goal_reaching near
  // the goal's window, or nothing passing the funnel).
  int finer = 0;
  for (const auto& c : r.cycles) finer += c.finer_sampling + c.goal_search_finer;
  EXPECT_EQ(calls, static_cast<int>(r.cycles.size()) + finer);
  ASSERT_EQ(r.ego.size(), plain.ego.size());
  for (std::size_t i = 0; i < r.ego.size(); ++i) {
    EXPECT_EQ(r.ego[i].position.x, plain.ego[i].position.x) << i;
    EXPECT_EQ(r.ego[i].position.y, plain.ego[i].position.y) << i;
  }
  auto broken = cfg;
  broken.batch_stage = [&](ff::soa::TrajectoryBatch& batch, const ff::kernels::ReferencePathView& path,
                           const ff::kernels::EvaluationSettings& settings, const ff::kernels::ObstacleSteps&,
                           const ff::kernels::ObstacleCostSettings&, const ff::kernels::CollisionScreenDisks&,
                           std::vector<ff::kernels::ScreenVerdict>& verdicts) {
    ff::kernels::evaluate(batch, path, settings, cfg.backend);
    verdicts.clear();  // the funnel then finds verdicts that do not cover the batch
  };
  const auto b = ff::planner::simulate(s, s.planning_problems.front(), broken);
  EXPECT_EQ(b.status, ff::planner::AgentStatus::error) << b.message;
}

TEST(ClosedLoop, TheBestFirstSearchDrivesAsTheWholeBatchStagesAndObserversSeeEveryCost) {
  // funnel.best_first (the default) against every stage over the whole batch: the same run, state by state, on the
  // project's scenario (a leader ahead) and on one with a parked car in the lane; an observer sees the same batch
  // (exact costs of every candidate, the same order) in both.
  for (const bool parked : {false, true}) {
    SCOPED_TRACE(parked ? "parked car" : "leader");
    // The blocked lane: a car standing 12 m ahead at 10 m/s (the run brakes, stands, then passes it).
    const auto s = parked ? blocked_lane(5.0 + 4.5 + 12.0, 10.0) : ff::planner::read_commonroad(ff::test::kScenario);
    auto cfg = ff::planner::PlannerConfig::defaults();
    ASSERT_TRUE(cfg.best_first);
    struct Seen {
      std::vector<double> costs;
      std::vector<std::uint32_t> order;
    };
    auto record = [](std::vector<Seen>& into) {
      return [&into](const ff::planner::CycleView& v) {
        Seen seen;
        for (std::uint32_t slot : v.order) seen.costs.push_back(v.batch.total_cost[slot]);
        seen.order.assign(v.order.begin(), v.order.end());
        into.push_back(std::move(seen));
      };
    };
    std::vector<Seen> best_seen, full_seen;
    const auto best = ff::planner::simulate(s, s.planning_problems.front(), cfg);
    const auto best_observed = ff::planner::simulate(s, s.planning_problems.front(), cfg, record(best_seen));
    auto full_cfg = cfg;
    full_cfg.best_first = false;
    const auto full = ff::planner::simulate(s, s.planning_problems.front(), full_cfg, record(full_seen));
    EXPECT_EQ(best.status, full.status);
    ASSERT_EQ(best.ego.size(), full.ego.size());
    ASSERT_EQ(best_observed.ego.size(), full.ego.size());
    for (std::size_t i = 0; i < best.ego.size(); ++i) {
      EXPECT_EQ(best.ego[i].position.x, full.ego[i].position.x) << i;
      EXPECT_EQ(best.ego[i].position.y, full.ego[i].position.y) << i;
      EXPECT_EQ(best.ego[i].velocity, full.ego[i].velocity) << i;
      EXPECT_EQ(best_observed.ego[i].position.x, full.ego[i].position.x) << i;
    }
    for (std::size_t c = 0; c < best.cycles.size(); ++c) {
      EXPECT_EQ(best.cycles[c].checked, full.cycles[c].checked) << "cycle " << c;
      EXPECT_EQ(best.cycles[c].outcome, full.cycles[c].outcome) << "cycle " << c;
    }
    ASSERT_EQ(best_seen.size(), full_seen.size());
    for (std::size_t c = 0; c < best_seen.size(); ++c) {
      EXPECT_EQ(best_seen[c].order, full_seen[c].order) << "cycle " << c;
      EXPECT_EQ(best_seen[c].costs, full_seen[c].costs) << "cycle " << c;
      if (HasFailure()) return;
    }
  }
}

TEST(ClosedLoop, ScenarioSideProblemsEndWithAStatusNotACrash) {
  auto s = ff::planner::read_commonroad(ff::test::kScenario);
  const auto cfg = ff::planner::PlannerConfig::defaults();
  // No route: the goal lanelet does not exist in the network any more.
  auto unreachable = s.planning_problems.front();
  unreachable.goals.resize(1);
  unreachable.goals[0].lanelets = {999};
  unreachable.goals[0].position.clear();
  auto r = ff::planner::simulate(s, unreachable, cfg);
  EXPECT_EQ(r.status, ff::planner::AgentStatus::error) << r.message;
  EXPECT_TRUE(r.scenario_side);
  ASSERT_EQ(r.ego.size(), 1u);
  EXPECT_EQ(r.ego[0].time_step, unreachable.initial.time_step);
  // A goal region beside the lanes (a parking strip 10 m off the road): named at once, not driven to.
  auto bay = s.planning_problems.front();
  bay.goals.resize(1);
  bay.goals[0].lanelets.clear();
  ff::planner::Shape strip;
  strip.kind = ff::planner::Shape::Kind::rectangle;
  strip.length = 13.0, strip.width = 0.15, strip.center = {60.0, -10.0};
  bay.goals[0].position = {strip};
  r = ff::planner::simulate(s, bay, cfg);
  EXPECT_EQ(r.status, ff::planner::AgentStatus::error);
  EXPECT_TRUE(r.scenario_side);
  EXPECT_NE(r.message.find("outside the lanelet network"), std::string::npos) << r.message;
  // A scenario time step the grid cannot hold (the planner follows other time steps: 3 s at 0.001 s would need
  // 3001 points).
  auto other_dt = s;
  other_dt.dt = 0.001;
  r = ff::planner::simulate(other_dt, s.planning_problems.front(), cfg);
  EXPECT_EQ(r.status, ff::planner::AgentStatus::error);
  EXPECT_FALSE(r.scenario_side);  // the planner's limit, not the scenario's
  EXPECT_NE(r.message.find("time step"), std::string::npos) << r.message;
  // Starting on an obstacle: collision at the initial step.
  auto on_car = s.planning_problems.front();
  on_car.initial.position = {30.0, 5.25};  // the parked car
  r = ff::planner::simulate(s, on_car, cfg);
  EXPECT_EQ(r.status, ff::planner::AgentStatus::collision) << r.message;
  EXPECT_TRUE(r.scenario_side);
  // The normal run is not scenario-side.
  EXPECT_FALSE(ff::planner::simulate(s, s.planning_problems.front(), cfg).scenario_side);
  // A bad configuration is the caller's error.
  auto bad = cfg;
  bad.level = 12;
  EXPECT_THROW(ff::planner::simulate(s, s.planning_problems.front(), bad), ff::InvalidInput);
}

}  // namespace
