// Which planned states meet a goal (fastfrenet/simulation/goal_reaching.hpp): point i at step k + i, the body's
// heading (course less the sideslip), point 0 (the state the vehicle is in) never.

#include "fastfrenet/simulation/goal_reaching.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace ff = fastfrenet;
using ff::planner::GoalState;
using ff::planner::Interval;
using ff::soa::PointQuantity;

namespace {

ff::planner::PlanningProblem problem_with(GoalState g) {
  ff::planner::PlanningProblem p;
  p.goals = {std::move(g)};
  return p;
}

/// One row of 5 points along x = 0, 1, .., 4 at y = 0, course 0.1 rad, 10 m/s, curvature kappa.
ff::soa::PointStates straight_row(double kappa) {
  ff::soa::PointStates s;
  s.resize(1, 5);
  for (std::size_t i = 0; i < 5; ++i) {
    s.value(PointQuantity::x, 0, i) = static_cast<double>(i);
    s.value(PointQuantity::heading, 0, i) = 0.1;
    s.value(PointQuantity::velocity, 0, i) = 10.0;
    s.value(PointQuantity::curvature, 0, i) = kappa;
  }
  return s;
}

/// A 1.2 m x 2 m box around (cx, 0), in time at step `step` only.
GoalState box_goal(double cx, int step) {
  GoalState g;
  ff::planner::Shape box;
  box.kind = ff::planner::Shape::Kind::rectangle, box.length = 1.2, box.width = 2.0, box.center = {cx, 0.0};
  g.position = {box};
  g.time_step = Interval{static_cast<double>(step), static_cast<double>(step)};
  return g;
}

TEST(GoalReaching, TheGoalsTimeMustMeetTheStepsAfterThisOne) {
  GoalState g;
  g.time_step = Interval{50, 60};
  const auto p = problem_with(g);
  EXPECT_TRUE(ff::planner::goal_time_within(p, 20, 31));   // steps 21..50
  EXPECT_FALSE(ff::planner::goal_time_within(p, 19, 31));  // 20..49
  EXPECT_TRUE(ff::planner::goal_time_within(p, 59, 31));   // 60..89
  EXPECT_FALSE(ff::planner::goal_time_within(p, 60, 31));  // 61..90
  EXPECT_TRUE(ff::planner::goal_time_within(problem_with(GoalState{}), 1000, 31));  // no time interval
  EXPECT_FALSE(ff::planner::goal_time_within(ff::planner::PlanningProblem{}, 0, 31));  // no goal at all
}

TEST(GoalReaching, APointMeetsTheGoalsPositionTimeVelocityAndOrientation) {
  const auto row = straight_row(0.0);
  const ff::planner::Scenario scenario;
  const int k = 40;
  GoalState g = box_goal(3.0, k + 3);  // point 3 is inside at step k + 3
  g.orientation = Interval{0.05, 0.15};
  g.velocity = Interval{9.0, 11.0};
  EXPECT_TRUE(ff::planner::states_reach_goal(row, 0, problem_with(g), scenario, k, 0.0));
  GoalState wrong_time = g;
  wrong_time.time_step = Interval{k + 2.0, k + 2.0};  // point 2 (x = 2) is outside the box
  EXPECT_FALSE(ff::planner::states_reach_goal(row, 0, problem_with(wrong_time), scenario, k, 0.0));
  GoalState too_fast = g;
  too_fast.velocity = Interval{10.5, 20.0};
  EXPECT_FALSE(ff::planner::states_reach_goal(row, 0, problem_with(too_fast), scenario, k, 0.0));
  GoalState turned = g;
  turned.orientation = Interval{0.12, 0.3};
  EXPECT_FALSE(ff::planner::states_reach_goal(row, 0, problem_with(turned), scenario, k, 0.0));
  // A vehicle a step behind the plan (lag 1) meets it too: not where only point 3 lies in the box at its one step
  // (point 2, at x = 2, is outside); yes where the interval is a step longer (point 3 at step k + 4), or where the
  // box also holds point 2 (at step k + 3 the lagging vehicle is there).
  EXPECT_FALSE(ff::planner::states_reach_goal(row, 0, problem_with(g), scenario, k, 0.0, 1));
  GoalState longer = g;
  longer.time_step = Interval{k + 3.0, k + 4.0};
  EXPECT_TRUE(ff::planner::states_reach_goal(row, 0, problem_with(longer), scenario, k, 0.0, 1));
  GoalState deeper = g;
  deeper.position.front().length = 2.4;  // x in [1.8, 4.2]
  EXPECT_TRUE(ff::planner::states_reach_goal(row, 0, problem_with(deeper), scenario, k, 0.0));
  EXPECT_TRUE(ff::planner::states_reach_goal(row, 0, problem_with(deeper), scenario, k, 0.0, 1));
  EXPECT_FALSE(ff::planner::states_reach_goal(row, 0, problem_with(deeper), scenario, k, 0.0, 2));  // x = 1 is out
  // The state the vehicle is in (point 0, step k) is not judged, as the closed loop judges states reached.
  EXPECT_FALSE(ff::planner::states_reach_goal(row, 0, problem_with(box_goal(0.0, k)), scenario, k, 0.0));
}

TEST(GoalReaching, TheBodyHeadingIsTheCourseLessTheSideslip) {
  // kappa 0.05 and b = 1.4: sideslip asin(0.07) = 0.0701 rad, the body at 0.0299 rad, its speed 10 cos(0.0701).
  const auto row = straight_row(0.05);
  const ff::planner::Scenario scenario;
  GoalState g = box_goal(3.0, 3);
  g.orientation = Interval{0.05, 0.15};
  EXPECT_TRUE(ff::planner::states_reach_goal(row, 0, problem_with(g), scenario, 0, 0.0));
  EXPECT_FALSE(ff::planner::states_reach_goal(row, 0, problem_with(g), scenario, 0, 1.4));
  g.orientation = Interval{0.0, 0.05};
  EXPECT_TRUE(ff::planner::states_reach_goal(row, 0, problem_with(g), scenario, 0, 1.4));
  g.velocity = Interval{9.99, 11.0};  // 10 cos(0.0701) = 9.975
  EXPECT_FALSE(ff::planner::states_reach_goal(row, 0, problem_with(g), scenario, 0, 1.4));
}

TEST(GoalReaching, DistancesToTheGoalAndLaneletGoalsAsOutlines) {
  ff::planner::Scenario scenario;
  ff::planner::Lanelet l;
  l.id = 7;
  l.left = {{0.0, 2.0}, {10.0, 2.0}}, l.right = {{0.0, -2.0}, {10.0, -2.0}}, l.center = {{0.0, 0.0}, {10.0, 0.0}};
  scenario.lanelets = {l};
  GoalState on_lanelet;
  on_lanelet.lanelets = {7};
  GoalState unknown;
  unknown.lanelets = {8};  // no such lanelet: never met, also as outlines
  const auto p = ff::planner::with_lanelet_outlines(problem_with(on_lanelet), scenario);
  ASSERT_EQ(p.goals.front().position.size(), 1u);
  EXPECT_TRUE(p.goals.front().lanelets.empty());
  EXPECT_NEAR(ff::planner::goal_distance(p, scenario, {15.0, 0.0}), 5.0, 1e-12);
  EXPECT_EQ(ff::planner::goal_distance(p, scenario, {5.0, 1.0}), 0.0);
  EXPECT_NEAR(ff::planner::goal_distance(problem_with(on_lanelet), scenario, {5.0, 6.0}), 4.0, 1e-12);
  EXPECT_EQ(ff::planner::goal_distance(problem_with(GoalState{}), scenario, {1e6, 0.0}), 0.0);  // no position
  const auto row = straight_row(0.0);  // x = 0..4 at y = 0: inside lanelet 7
  EXPECT_TRUE(ff::planner::states_reach_goal(row, 0, p, scenario, 0, 0.0));
  const auto q = ff::planner::with_lanelet_outlines(problem_with(unknown), scenario);
  EXPECT_EQ(q.goals.front().lanelets, std::vector<ff::planner::ElementId>{8});
  EXPECT_FALSE(ff::planner::states_reach_goal(row, 0, q, scenario, 0, 0.0));
}

TEST(GoalReaching, TheFirstPointThatMeetsTheGoal) {
  const auto row = straight_row(0.0);
  const ff::planner::Scenario scenario;
  GoalState g = box_goal(3.0, 3);
  g.time_step = Interval{0.0, 10.0};
  g.position.front().length = 2.4;  // x in [1.8, 4.2]: points 2..4
  EXPECT_EQ(ff::planner::first_goal_point(row, 0, problem_with(g), scenario, 0, 0.0), 2);
  g.time_step = Interval{3.0, 10.0};  // point i at step i: from point 3
  EXPECT_EQ(ff::planner::first_goal_point(row, 0, problem_with(g), scenario, 0, 0.0), 3);
  EXPECT_EQ(ff::planner::first_goal_point(row, 0, problem_with(box_goal(9.0, 3)), scenario, 0, 0.0), -1);
}

TEST(GoalReaching, TheCurvatureRateBrokenOnlyAtTheStart) {
  // Curvature steps of 0.1 per 0.1 s (rate 1) against a limit of 0.5 1/(m s), at the points given.
  auto row_with_steps = [](std::initializer_list<std::size_t> jumps) {
    ff::soa::PointStates s;
    s.resize(1, 8);
    double kappa = 0.0;
    for (std::size_t i = 0; i < 8; ++i) {
      if (std::find(jumps.begin(), jumps.end(), i) != jumps.end()) kappa += 0.1;
      s.value(PointQuantity::curvature, 0, i) = kappa;
    }
    return s;
  };
  using ff::planner::curvature_rate_only_at_start;
  EXPECT_TRUE(curvature_rate_only_at_start(row_with_steps({}), 0, 0.5, 0.1, 7));
  EXPECT_TRUE(curvature_rate_only_at_start(row_with_steps({1, 2}), 0, 0.5, 0.1, 7));  // an initial run
  EXPECT_FALSE(curvature_rate_only_at_start(row_with_steps({1, 2, 4}), 0, 0.5, 0.1, 7));  // again at 4
  EXPECT_TRUE(curvature_rate_only_at_start(row_with_steps({1, 2, 4}), 0, 0.5, 0.1, 3));   // ... after `until`
  EXPECT_FALSE(curvature_rate_only_at_start(row_with_steps({5}), 0, 0.5, 0.1, 7));       // on the way only
  EXPECT_TRUE(curvature_rate_only_at_start(row_with_steps({1, 2}), 0, 1.5, 0.1, 7));  // within a higher limit
}

}  // namespace
