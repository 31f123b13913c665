#include "fastfrenet/scenario/goal.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace ff = fastfrenet;
using namespace ff::planner;

namespace {

Scenario two_lanelets() {
  Scenario s;
  Lanelet a;
  a.id = 1;
  a.left = {{0, 3.5}, {50, 3.5}};
  a.right = {{0, 0}, {50, 0}};
  Lanelet b = a;
  b.id = 2;
  b.left = {{50, 3.5}, {80, 13.5}};
  b.right = {{50, 0}, {80, 10}};
  s.lanelets = {a, b};
  return s;
}

State at(double x, double y, int k = 50, double v = 10.0, double theta = 0.0) {
  State st;
  st.position = {x, y};
  st.time_step = k;
  st.velocity = v;
  st.orientation = theta;
  return st;
}

TEST(Goal, IntervalsAreClosed) {
  const Scenario s = two_lanelets();
  GoalState g;
  g.time_step = Interval{40, 60};
  g.velocity = Interval{5, 15};
  EXPECT_TRUE(goal_state_reached(g, s, at(0, 0, 40, 5.0)));
  EXPECT_TRUE(goal_state_reached(g, s, at(0, 0, 60, 15.0)));
  EXPECT_FALSE(goal_state_reached(g, s, at(0, 0, 61, 10.0)));
  EXPECT_FALSE(goal_state_reached(g, s, at(0, 0, 50, 15.0001)));
  GoalState survival;  // time only
  survival.time_step = Interval{33, 33};
  EXPECT_TRUE(goal_state_reached(survival, s, at(1e6, -1e6, 33)));
}

TEST(Goal, OrientationIntervalsWrapAroundPi) {
  const Interval across{2.9, 3.3};  // crosses +pi
  EXPECT_TRUE(angle_interval_contains(across, 3.1));
  EXPECT_TRUE(angle_interval_contains(across, -3.1));  // = 3.18 after wrapping
  EXPECT_TRUE(angle_interval_contains(across, 3.29 - 2 * std::numbers::pi));
  EXPECT_FALSE(angle_interval_contains(across, -2.9));
  EXPECT_TRUE(angle_interval_contains({-0.5, 0.5}, 2 * std::numbers::pi + 0.2));
  EXPECT_FALSE(angle_interval_contains({-0.5, 0.5}, 0.51));
}

TEST(Goal, ShapesIncludeTheirBoundary) {
  Shape r;
  r.kind = Shape::Kind::rectangle;
  r.length = 10, r.width = 4, r.center = {20, 0}, r.orientation = std::numbers::pi / 2;  // 4 wide in x, 10 in y
  EXPECT_TRUE(shape_contains(r, {22.0, 5.0}));    // corner
  EXPECT_TRUE(shape_contains(r, {18.0, -1.0}));   // edge
  EXPECT_FALSE(shape_contains(r, {22.1, 0.0}));
  EXPECT_FALSE(shape_contains(r, {20.0, 5.1}));
  Shape c;
  c.kind = Shape::Kind::circle;
  c.radius = 2, c.center = {1, 1};
  EXPECT_TRUE(shape_contains(c, {3, 1}));
  EXPECT_FALSE(shape_contains(c, {3.01, 1}));
  Shape p;
  p.kind = Shape::Kind::polygon;
  p.vertices = {{0, 0}, {4, 0}, {4, 4}, {0, 4}, {0, 0}};  // closed
  EXPECT_TRUE(shape_contains(p, {4, 2}));
  EXPECT_TRUE(shape_contains(p, {2, 2}));
  EXPECT_FALSE(shape_contains(p, {4.001, 2}));
}

TEST(Goal, LaneletGoalsUseTheVehicleCentreAndAnyLanelet) {
  const Scenario s = two_lanelets();
  GoalState g;
  g.time_step = Interval{0, 100};
  g.lanelets = {2};
  EXPECT_TRUE(goal_state_reached(g, s, at(60, 5)));
  EXPECT_TRUE(goal_state_reached(g, s, at(50, 0)));  // the shared corner is on the boundary
  EXPECT_FALSE(goal_state_reached(g, s, at(40, 1)));  // lanelet 1
  EXPECT_EQ(lanelet_polygon(s.lanelets[1]).size(), 4u);
}

TEST(Goal, PlanningProblemIsAnOrOverGoalStates) {
  const Scenario s = two_lanelets();
  PlanningProblem p;
  GoalState early, late;
  early.time_step = Interval{10, 20};
  early.lanelets = {1};
  late.time_step = Interval{50, 60};
  late.lanelets = {2};
  p.goals = {early, late};
  EXPECT_TRUE(goal_reached(p, s, at(10, 1, 15)));
  EXPECT_TRUE(goal_reached(p, s, at(60, 5, 55)));
  EXPECT_FALSE(goal_reached(p, s, at(10, 1, 55)));
  EXPECT_FALSE(goal_reached(PlanningProblem{}, s, at(10, 1, 15)));
}

TEST(Goal, GoalOnRoadNeedsSomeLaneletToOverlapTheRegion) {
  const Scenario s = two_lanelets();
  PlanningProblem p;
  GoalState g;
  Shape bay;  // a thin parking strip beside lanelet 1 (y < 0): not reachable without leaving the road
  bay.kind = Shape::Kind::rectangle;
  bay.length = 13.0, bay.width = 0.15, bay.center = {20.0, -3.0};
  g.position = {bay};
  p.goals = {g};
  EXPECT_FALSE(goal_on_road(p, s));
  // The same strip overlapping the lanelet only at its far corner (the centre stays off the road).
  p.goals[0].position[0].center = {20.0, -0.05}, p.goals[0].position[0].width = 0.15;
  EXPECT_TRUE(goal_on_road(p, s));
  // A circle off the road, then touching it; a polygon off the road.
  Shape c;
  c.kind = Shape::Kind::circle, c.radius = 1.0, c.center = {20.0, -1.5};
  p.goals[0].position = {c};
  EXPECT_FALSE(goal_on_road(p, s));
  p.goals[0].position[0].radius = 1.6;
  EXPECT_TRUE(goal_on_road(p, s));
  Shape poly;
  poly.kind = Shape::Kind::polygon, poly.vertices = {{0, -10}, {10, -10}, {10, -5}, {0, -5}};
  p.goals[0].position = {poly};
  EXPECT_FALSE(goal_on_road(p, s));
  // Any other goal state on the road, a lanelet goal, or no position at all: reachable.
  GoalState on_lanelet;
  on_lanelet.lanelets = {2};
  p.goals.push_back(on_lanelet);
  EXPECT_TRUE(goal_on_road(p, s));
  p.goals = {GoalState{}};
  EXPECT_TRUE(goal_on_road(p, s));
}

}  // namespace
