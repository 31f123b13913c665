// Goal time windows in the closed loop (CommonRoad's definition: a problem is solved by a state that meets every
// condition of a goal state, its time included): the exact status and final step for arrivals before, inside and
// after a window, judged against the goal semantics of scenario/goal.hpp.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <utility>
#include <string>

#include "fastfrenet/scenario/goal.hpp"
#include "fastfrenet/simulation/closed_loop.hpp"
#include "fixtures/road.hpp"
#include "fixtures/scenario.hpp"

namespace ff = fastfrenet;
using ff::planner::AgentStatus;

namespace {

/// The test scenario with one goal: lanelet 3 (x in [50, 80], the right lane), velocity in [5, 15] m/s, time in
/// [lo, hi]; the second goal (a box at x = 70) is removed.
ff::planner::Scenario with_window(double lo, double hi) {
  auto s = ff::planner::read_commonroad(ff::test::kScenario);
  auto& goals = s.planning_problems.front().goals;
  goals.resize(1);
  goals[0].time_step = ff::planner::Interval{lo, hi};
  return s;
}

/// No state before the last meets the whole goal; the last does (the run ended at the first one).
void expect_first_goal_state_is_last(const ff::planner::Scenario& s, const ff::planner::SimulationResult& r) {
  const auto& problem = s.planning_problems.front();
  ASSERT_FALSE(r.ego.empty());
  for (std::size_t i = 1; i + 1 < r.ego.size(); ++i)
    EXPECT_FALSE(ff::planner::goal_reached(problem, s, r.ego[i])) << "step " << r.ego[i].time_step;
  EXPECT_TRUE(ff::planner::goal_reached(problem, s, r.ego.back())) << "step " << r.ego.back().time_step;
}

TEST(GoalWindow, EnteredEarlyTheEgoWaitsInsideTheRegionUntilTheWindowOpens) {
  // The ego starts inside lanelet 3 at 8 m/s; the window opens at step 30: it slows down to stay in the 30 m
  // lanelet and the run ends exactly when the window opens.
  auto s = with_window(30, 40);
  auto& p = s.planning_problems.front();
  p.initial.position = {52.0, 1.75};
  const auto r = ff::planner::simulate(s, p, ff::planner::PlannerConfig::defaults());
  EXPECT_EQ(r.status, AgentStatus::goal_reached) << ff::planner::status_name(r.status) << ": " << r.message;
  EXPECT_EQ(r.final_step, 30);
  expect_first_goal_state_is_last(s, r);
  for (const auto& st : r.ego) EXPECT_LE(st.position.x, 80.0) << "left the region at step " << st.time_step;
}

TEST(GoalWindow, InTimeTheRunEndsAtTheFirstStateInsideTheWindow) {
  auto s = with_window(40, 60);
  const auto& p = s.planning_problems.front();
  const auto r = ff::planner::simulate(s, p, ff::planner::PlannerConfig::defaults());
  EXPECT_EQ(r.status, AgentStatus::goal_reached) << ff::planner::status_name(r.status) << ": " << r.message;
  EXPECT_GE(r.final_step, 40);
  EXPECT_LE(r.final_step, 60);
  expect_first_goal_state_is_last(s, r);
}

TEST(GoalWindow, LateTheEgoHurriesAndEndsOutOfTimeOnArrival) {
  // 48 m to the lanelet by step 30 cannot be driven within the speed limit: the ego goes as fast as allowed and
  // the run ends out of time when it arrives (before the time limit, int(1.7 x 30) = 51), saying why.
  auto s = with_window(20, 30);
  std::erase_if(s.obstacles, [](const auto& o) { return o.role == ff::planner::Obstacle::Role::dynamic_obstacle; });
  const auto& p = s.planning_problems.front();
  const auto r = ff::planner::simulate(s, p, ff::planner::PlannerConfig::defaults());
  EXPECT_EQ(r.status, AgentStatus::goal_reached_out_of_time) << ff::planner::status_name(r.status) << ": " << r.message;
  EXPECT_GT(r.final_step, 30);
  EXPECT_NE(r.message.find("after its time interval"), std::string::npos) << r.message;
  // Inside the goal's lanelet and velocity interval, only the time is missed.
  auto untimed = p;
  untimed.goals[0].time_step.reset();
  EXPECT_TRUE(ff::planner::goal_reached(untimed, s, r.ego.back()));
  EXPECT_FALSE(ff::planner::goal_reached(p, s, r.ego.back()));
  // It hurried: up to the speed limit (13.89 m/s, sign 274 of the scenario) from its initial 8 m/s.
  double v_max = 0.0;
  for (const auto& st : r.ego) v_max = std::max(v_max, st.velocity);
  EXPECT_GT(v_max, 13.0);
  EXPECT_LT(v_max, 13.89 + 0.3);
}

TEST(GoalWindow, TheInitialStateIsNotJudgedAgainstTheGoal) {
  // A goal the initial state already meets (lanelet 1, where the ego starts, at any time from 0): not solved at
  // step 0, but at step 1, its first judged state.
  auto s = ff::planner::read_commonroad(ff::test::kScenario);
  auto& p = s.planning_problems.front();
  p.goals.resize(1);
  p.goals[0].lanelets = {1};
  p.goals[0].position.clear();
  p.goals[0].time_step = ff::planner::Interval{0, 50};
  ASSERT_TRUE(ff::planner::goal_reached(p, s, p.initial));
  const auto r = ff::planner::simulate(s, p, ff::planner::PlannerConfig::defaults());
  EXPECT_EQ(r.status, AgentStatus::goal_reached) << r.message;
  EXPECT_EQ(r.final_step, 1);
}

TEST(GoalWindow, AGoalNothingCanMeetIsScenarioSide) {
  // Issue 18: goals in the past, at unreachable velocities or none at all ran to the time limit. Each ends at the
  // initial step as a scenario-side error that names the reason; a problem with one such goal and one that can be
  // met still runs and reaches the other.
  const auto base = ff::planner::read_commonroad(ff::test::kScenario);
  const auto cfg = ff::planner::PlannerConfig::defaults();
  const auto run = [&](const std::function<void(ff::planner::PlanningProblem&)>& edit) {
    auto s = base;
    edit(s.planning_problems.front());
    return ff::planner::simulate(s, s.planning_problems.front(), cfg);
  };
  const std::pair<std::function<void(ff::planner::PlanningProblem&)>, std::string> cases[] = {
      {[](auto& p) { p.goals.clear(); }, "has no goal state"},
      {[](auto& p) {
         p.initial.time_step = 40;
         for (auto& g : p.goals) g.time_step = ff::planner::Interval{10, 30};
       },
       "goal 1: its time interval [10, 30] ends before the initial time step 40; goal 2: its time interval"},
      {[](auto& p) {
         for (auto& g : p.goals) g.velocity = ff::planner::Interval{60, 70};
       },
       "goal 1: its velocity interval [60, 70] m/s lies above the vehicle's top speed 50.8 m/s"},
      {[](auto& p) {
         for (auto& g : p.goals) g.velocity = ff::planner::Interval{-5, -1};
       },
       "lies below 0"}};
  for (const auto& [edit, reason] : cases) {
    const auto r = run(edit);
    EXPECT_EQ(r.status, AgentStatus::error) << reason;
    EXPECT_TRUE(r.scenario_side) << reason;
    EXPECT_NE(r.message.find(reason), std::string::npos) << r.message;
    EXPECT_EQ(r.cycles.size(), 0u) << reason;
  }
  const auto one_left = run([](auto& p) { p.goals.front().velocity = ff::planner::Interval{60, 70}; });
  EXPECT_FALSE(one_left.scenario_side) << one_left.message;
  EXPECT_EQ(one_left.status, AgentStatus::goal_reached) << one_left.message;
}

TEST(GoalWindow, AGoalInTheNeighbourLaneIsReachedInTimeByAnEarlyLaneChange) {
  // Two 400 m lanes; the ego at 30 m/s in lane 1, the goal: lane 2 by step 50 (5 s). The route's lane change
  // crosses over within behaviour.lane_change_time (4 s at 30 m/s = 120 m) from the ego: the run ends goal_reached
  // inside the window. Crossing along the whole pair (lane_change_time 0, as before) the ego's centre reaches lane 2
  // only near the pair's middle, after the window (as DEU_A9-2_1 of the shared set, step 52 for a window to 50).
  auto s = ff::test::two_parallel_lanes(400.0);
  ff::planner::PlanningProblem p;
  p.id = 1;
  p.initial.position = {20.0, 1.75}, p.initial.velocity = 30.0;
  p.goals.resize(1);
  p.goals[0].lanelets = {2};
  p.goals[0].time_step = ff::planner::Interval{0, 50};
  s.planning_problems = {p};
  auto cfg = ff::planner::PlannerConfig::defaults();
  ASSERT_EQ(cfg.lane_change_time, 4.0);
  const auto early = ff::planner::simulate(s, p, cfg);
  EXPECT_EQ(early.status, AgentStatus::goal_reached) << early.message;
  EXPECT_LE(early.final_step, 50);
  expect_first_goal_state_is_last(s, early);
  cfg.lane_change_time = 0.0;
  cfg.prefer_goal_reaching = false;  // the reference alone (with it, a candidate that crosses earlier is taken)
  const auto whole = ff::planner::simulate(s, p, cfg);
  EXPECT_EQ(whole.status, AgentStatus::goal_reached_out_of_time) << whole.message;
  EXPECT_GT(whole.final_step, 50);
  std::printf("goal in the neighbour lane by step 50: step %d with the early lane change, %d (%s) along the pair\n",
              early.final_step, whole.final_step, std::string(ff::planner::status_name(whole.status)).c_str());
}

}  // namespace
