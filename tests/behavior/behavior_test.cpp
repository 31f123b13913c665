// The behaviour planner's target speed (module M2) on the project's overtaking scenarios: following at a time gap,
// overtaking when the left lane stays free, waiting for oncoming traffic, stopping at a red light and at the
// route's end, arriving within the goal's time window.

#include "fastfrenet/behavior/behavior.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "fastfrenet/frame/spline_fit.hpp"

namespace ff = fastfrenet;
using ff::planner::SpeedReason;

namespace {

struct World {
  ff::planner::Scenario scenario;
  ff::planner::Route route;
  std::optional<ff::planner::CurvilinearFrame> frame;
  explicit World(const std::string& name) {
    std::ifstream in(std::string(FASTFRENET_SOURCE_DIR) + "/data/scenarios/" + name + ".xml");
    std::stringstream text;
    text << in.rdbuf();
    scenario = ff::planner::read_commonroad(text.str());
    route = *ff::planner::plan_route(scenario, scenario.planning_problems.front());
    frame.emplace(ff::planner::fit_reference_path(route.centre_line, {.tolerance = 0.05}).path);
  }
  ff::planner::BehaviorPlanner planner(ff::planner::BehaviorSettings settings = {}) const {
    return {scenario, scenario.planning_problems.front(), route, *frame, 20.0, 25.0, 4.508, 1.61, {}, settings};
  }
};

ff::kernels::FrenetState at(double s, double v, double d = 0.0) {
  ff::kernels::FrenetState x{};
  x.s = s, x.s_dot = v, x.d = d;
  return x;
}

TEST(Behavior, FollowsASlowerVehicleAtTheTimeGapWhenOvertakingIsOff) {
  const World w("ZAM_Overtaking-1_1_T-1");
  ff::planner::BehaviorSettings settings;
  settings.overtake = false;
  const auto bp = w.planner(settings);
  // Step 0: the leader's centre is at x = 45 (s = 45 on the straight road), 13 m/s.
  const auto d = bp.decide(0, at(15.0, 13.0));
  ASSERT_TRUE(d.leader.has_value());
  EXPECT_EQ(*d.leader, 10);
  const double gap = 45.0 - 15.0 - 0.5 * 4.508 - 0.5 * 4.5;
  EXPECT_NEAR(d.gap, gap, 0.05);
  const double expected = 13.0 + settings.gap_gain * (gap - settings.standstill_gap - settings.time_gap * 13.0);
  EXPECT_EQ(d.reason, SpeedReason::following);
  EXPECT_NEAR(d.target, expected, 0.05);
  // Too close: slower than the leader; far beyond the lookahead: cruise.
  EXPECT_LT(bp.decide(0, at(35.0, 13.0)).target, 13.0);
  const auto far = bp.decide(0, at(-80.0, 13.0));
  EXPECT_FALSE(far.leader.has_value());
  EXPECT_EQ(far.reason, SpeedReason::cruise);
  // A vehicle in the other lane is no leader.
  EXPECT_FALSE(bp.decide(0, at(15.0, 13.0, 3.5)).leader.has_value());
}

TEST(Behavior, FollowsCloserWhenCruiseWouldArriveAfterTheGoalWindow) {
  World w("ZAM_Overtaking-1_1_T-1");
  w.scenario.traffic_signs.clear();
  ff::planner::BehaviorSettings settings;
  settings.overtake = false;
  const double gap = 45.0 - 15.0 - 0.5 * 4.508 - 0.5 * 4.5;  // to the leader (13 m/s), as above
  auto following = [&](double time_gap) {
    return 13.0 + settings.gap_gain * (gap - settings.standstill_gap - time_gap * 13.0);
  };
  auto decide = [&](ff::planner::Interval window, const ff::planner::BehaviorSettings& st) {
    auto problem = w.scenario.planning_problems.front();
    problem.goals.front().time_step = window;
    const ff::planner::BehaviorPlanner bp(w.scenario, problem, w.route, *w.frame, 20.0, 25.0, 4.508, 1.61, {}, st);
    return bp.decide(0, at(15.0, 13.0));
  };
  // 485 m in 25 s x 0.9 needs 21.6 m/s, more than cruise (20): late, so the leader is followed at late_time_gap.
  const auto late = decide({150, 250}, settings);
  EXPECT_EQ(late.reason, SpeedReason::following);
  EXPECT_NEAR(late.target, following(settings.late_time_gap), 0.05);
  EXPECT_LT(settings.late_time_gap, settings.time_gap);
  // In time (cruise arrives before the window's end, the pace to its start is above cruise): time_gap.
  const auto in_time = decide({200, 400}, settings);
  EXPECT_EQ(in_time.reason, SpeedReason::following);
  EXPECT_NEAR(in_time.target, following(settings.time_gap), 0.05);
  // late_time_gap is at most time_gap.
  ff::planner::BehaviorSettings shorter = settings;
  shorter.time_gap = 0.5;
  EXPECT_NEAR(decide({150, 250}, shorter).target, following(0.5), 0.05);
}

TEST(Behavior, OvertakesWhenTheLeftLaneIsFreeAndWaitsForOncomingTraffic) {
  const World free_road("ZAM_Overtaking-1_1_T-1");
  const auto d = free_road.planner().decide(0, at(15.0, 13.0));
  EXPECT_EQ(d.reason, SpeedReason::overtaking);
  EXPECT_DOUBLE_EQ(d.target, 20.0);
  // The oncoming vehicle starts at x = 330 at 13 m/s: passing (about 6 s at +7 m/s) would meet it.
  const World oncoming("ZAM_OvertakingOncoming-1_1_T-1");
  const auto bp = oncoming.planner();
  const auto wait = bp.decide(0, at(15.0, 13.0));
  EXPECT_EQ(wait.reason, SpeedReason::following);
  EXPECT_LT(wait.target, 20.0);
  // Once it has gone by (step 150: it is at x = 135, behind an ego at 200 behind the leader at 240), the lane is free.
  const auto go = bp.decide(150, at(200.0, 13.0));
  EXPECT_EQ(go.reason, SpeedReason::overtaking) << ff::planner::speed_reason_name(go.reason);
}

TEST(Behavior, StopsAtARedLightAndAtTheRouteEnd) {
  World w("ZAM_Overtaking-1_1_T-1");
  // A red light at the end of the ego's lanelet (x = 600).
  ff::planner::TrafficLight light;
  light.id = 200;
  light.cycle = {{.duration = 100, .color = ff::planner::TrafficLight::Color::red},
                 {.duration = 100, .color = ff::planner::TrafficLight::Color::green}};
  w.scenario.traffic_lights.push_back(light);
  for (auto& l : w.scenario.lanelets)
    if (l.id == 1) l.traffic_lights.push_back(200);
  ff::planner::BehaviorSettings settings;
  settings.stop_at_route_end = false;
  const auto bp = w.planner(settings);
  const double a = settings.comfortable_deceleration;
  const double end = w.frame->project({600.0, 1.75}).s;
  auto d = bp.decide(50, at(580.0, 12.0));  // red: brake towards the stop line
  EXPECT_EQ(d.reason, SpeedReason::red_light);
  const double front = 0.5 * 4.508;  // the stop distance is the front bumper's
  EXPECT_NEAR(d.target, std::sqrt(2.0 * a * (end - settings.stop_margin - front - 580.0)), 1e-6);
  d = bp.decide(150, at(580.0, 12.0));  // green
  EXPECT_NE(d.reason, SpeedReason::red_light);
  // Red, too close for the comfortable stop but within red_light_max_deceleration (8 m/s^2 stops 20 m/s in 25 m):
  // stop now, it is never passed.
  d = bp.decide(50, at(end - settings.stop_margin - front - 30.0, 20.0));
  EXPECT_EQ(d.reason, SpeedReason::red_light);
  EXPECT_EQ(d.target, 0.0);
  d = bp.decide(50, at(end - settings.stop_margin - front - 10.0, 10.0));  // 10 m/s in 10 m: 5 m/s^2, below twice a
  EXPECT_EQ(d.reason, SpeedReason::red_light);
  EXPECT_NEAR(d.target, std::sqrt(2.0 * a * 10.0), 1e-9);
  d = bp.decide(50, at(end - settings.stop_margin - front - 5.0, 0.0));  // standing before it: stays
  EXPECT_EQ(d.reason, SpeedReason::red_light);
  EXPECT_NEAR(d.target, std::sqrt(2.0 * a * 5.0), 1e-9);
  // Red and beyond the limit (20 m/s, 15 m: 13.3 m/s^2): passed, and the decision says so.
  d = bp.decide(50, at(end - settings.stop_margin - front - 15.0, 20.0));
  EXPECT_EQ(d.reason, SpeedReason::red_light_passed);
  // Yellow, too close for twice the comfortable deceleration: go through (it turned while arriving).
  w.scenario.traffic_lights.back().cycle = {{.duration = 100, .color = ff::planner::TrafficLight::Color::yellow}};
  d = w.planner(settings).decide(50, at(595.0, 20.0));
  EXPECT_NE(d.reason, SpeedReason::red_light);
  EXPECT_NE(d.reason, SpeedReason::red_light_passed);
  d = w.planner(settings).decide(50, at(540.0, 12.0));  // yellow, far enough: stop
  EXPECT_EQ(d.reason, SpeedReason::red_light);
  // The route's end: as at a stop line, the front bumper stops stop_margin before it (the centre is x.s; with the
  // centre there instead, the box stood 1.25 m past the end of the map).
  const World plain("ZAM_Overtaking-1_1_T-1");
  d = plain.planner().decide(50, at(590.0, 10.0));
  EXPECT_EQ(d.reason, SpeedReason::route_end);
  EXPECT_NEAR(d.target, std::sqrt(2.0 * a * (plain.frame->path_end() - 1.0 - front - 590.0)), 1e-6);
  // Behind a wall at the end while red_light_max_deceleration can still stop the ego (10 m/s: 6.25 m), not beyond.
  ASSERT_TRUE(d.stop_line_s.has_value());
  EXPECT_DOUBLE_EQ(*d.stop_line_s, plain.frame->path_end());
  EXPECT_FALSE(plain.planner().decide(50, at(590.0, 25.0)).stop_line_s.has_value());
}

/// 100 m straight along x, then a circle of radius 20 m over 3 rad (to the left), every 0.5 m / 0.05 rad.
std::vector<ff::planner::Point2> straight_then_curve() {
  std::vector<ff::planner::Point2> road;
  for (int i = 0; i <= 200; ++i) road.push_back({0.5 * i, 0.0});
  for (int i = 1; i <= 60; ++i) {
    const double phi = i * 3.0 / 60.0;
    road.push_back({100.0 + 20.0 * std::sin(phi), 20.0 - 20.0 * std::cos(phi)});
  }
  return road;
}

TEST(Behavior, SlowsDownForCurvesAhead) {
  // The reference: 100 m straight, then a circle of radius 20 m (about 180 degrees). The curve speed on the circle
  // is sqrt(a_lat R) (6 m/s^2 by default: 11 m/s, or less where the curvature rate limits); before it the target
  // brakes towards it at the comfortable deceleration.
  World w("ZAM_Overtaking-1_1_T-1");
  w.scenario.obstacles.clear();
  const std::vector<ff::planner::Point2> road = straight_then_curve();
  w.frame.emplace(ff::planner::fit_reference_path(road, {.tolerance = 0.05}).path);
  ff::planner::BehaviorSettings settings;
  settings.stop_at_route_end = false;
  settings.curve_preview = 0.0;  // the braking measured from the ego's own position (the preview: below)
  auto no_goal = w.scenario.planning_problems.front();
  no_goal.goals.clear();
  const ff::planner::BehaviorPlanner bp(w.scenario, no_goal, w.route, *w.frame, 20.0, 25.0, 4.508, 1.61, {}, settings,
                                        0.155);
  const double a = settings.comfortable_deceleration;
  const double on_curve = std::sqrt(settings.lateral_acceleration_max * 20.0);
  const auto far = bp.decide(0, at(0.0, 20.0));  // 100 m before: sqrt(120 + 600) = 27 > 20
  EXPECT_EQ(far.reason, SpeedReason::cruise);
  const auto before = bp.decide(0, at(80.0, 20.0));
  EXPECT_EQ(before.reason, SpeedReason::curve);
  // The full curvature is reached within a few metres after s = 100 (the fit rounds the junction).
  // So at s = 80 the braking distance to the full curvature is 20 to 26 m (measured: 24.8 m).
  EXPECT_LE(before.target, std::sqrt(on_curve * on_curve + 2.0 * a * 26.0));
  EXPECT_GE(before.target, std::sqrt(on_curve * on_curve + 2.0 * a * 20.0));
  const auto in = bp.decide(0, at(130.0, 9.0));
  EXPECT_EQ(in.reason, SpeedReason::curve);
  // On the circle the fit's curvature is 1/20 to well under 0.2 % (tolerance 0.05 m), so the target is
  // sqrt(a_lat R) to 0.1 % (measured: 10.9540 against 10.9545 m/s); the curvature rate does not bind here.
  EXPECT_NEAR(in.target, on_curve, 1e-3 * on_curve);
  // With a preview of p seconds the braking is measured from p x v ahead: at s = 80 and 20 m/s with p = 1 the
  // target is the one from s = 100 without it (the knots in between are on the straight), and lower than at 80.
  ff::planner::BehaviorSettings previewing = settings;
  previewing.curve_preview = 1.0;
  const ff::planner::BehaviorPlanner ahead(w.scenario, no_goal, w.route, *w.frame, 20.0, 25.0, 4.508, 1.61, {},
                                           previewing, 0.155);
  const auto early = ahead.decide(0, at(80.0, 20.0));
  EXPECT_EQ(early.reason, SpeedReason::curve);
  EXPECT_NEAR(early.target, bp.decide(0, at(100.0, 20.0)).target, 1e-9);
  EXPECT_LT(early.target, before.target - 1.0);
  EXPECT_EQ(ahead.decide(0, at(0.0, 20.0)).reason, SpeedReason::cruise);  // 80 m of braking distance: sqrt(600) > 20
  EXPECT_NEAR(ahead.decide(0, at(130.0, 9.0)).target, in.target, 1e-9);  // on the circle: its speed
}

TEST(Behavior, ArrivesShortlyAfterTheGoalWindowOpens) {
  World w("ZAM_Overtaking-1_1_T-1");
  auto& goal = w.scenario.planning_problems.front().goals.front();
  // Enters x = 480 between 30 and 40 s: aim at 30 + 2 s, less the 1 s lead where the goal lets the ego wait (no
  // velocity interval above 0: it waits inside the region for the window).
  goal.time_step = ff::planner::Interval{300, 400};
  w.scenario.obstacles.clear();
  const auto bp = w.planner();
  ASSERT_TRUE(bp.goal_s().has_value());
  EXPECT_NEAR(*bp.goal_s(), w.frame->project({500.0, 1.75}).s, 1e-6);  // the rectangle's centre
  const auto d = bp.decide(0, at(15.0, 13.0));
  EXPECT_EQ(d.reason, SpeedReason::goal_window);
  // The pace v covers the distance D in 31 s with the speed-up from 13 m/s at the comfortable 3 m/s^2:
  // D / v + (v - 13)^2 / (2 * 3 * v) = 31, i.e. v^2 - 212 v + 169 + 6 D = 0 (the pace search is to 1e-3 m/s).
  auto pace = [](double dist, double t, double v0, double a) {  // the smaller root of the quadratic above
    const double b = 2.0 * v0 + 2.0 * a * t, c = v0 * v0 + 2.0 * a * dist;
    return 0.5 * (b - std::sqrt(b * b - 4.0 * c));
  };
  EXPECT_NEAR(d.target, pace(*bp.goal_s() - 15.0, 31.0, 13.0, 3.0), 2e-3);
  EXPECT_GT(d.target, (*bp.goal_s() - 15.0) / 31.0);
  // Late: cruise (20 m/s) would arrive after the window, so faster (with a tenth of the time left as margin), up to
  // the cap (25 m/s).
  w.scenario.traffic_signs.clear();  // no limit on the lanelet: the cap bounds the hurry
  auto late = w.scenario.planning_problems.front();
  late.goals.front().time_step = ff::planner::Interval{150, 250};  // 485 m in 25 s x 0.9: 21.6 m/s
  const ff::planner::BehaviorPlanner hurry(w.scenario, late, w.route, *w.frame, 20.0, 25.0, 4.508, 1.61, {});
  const auto h = hurry.decide(0, at(15.0, 13.0));
  EXPECT_EQ(h.reason, SpeedReason::goal_window);
  EXPECT_NEAR(h.target, pace(*bp.goal_s() - 15.0, 22.5, 13.0, 3.0), 2e-3);
  EXPECT_DOUBLE_EQ(hurry.decide(100, at(15.0, 13.0)).target, 25.0);  // 15 s left: capped
}

TEST(Behavior, TheGoalWindowsPacePaysForASlowCurveOnTheStraightBeforeIt) {
  // 100 m straight, then a circle of radius 20 m (curve speed sqrt(6 * 20) = 10.95 m/s) with the goal at its end,
  // 12 s ahead (window [110, 150] steps: aim 11 + 2 s, less the 1 s lead). The distance over the time (13.3 m/s)
  // would arrive late, as the curve holds the ego below it; the pace v with 100 / v + L / 10.95 = 12 arrives in time.
  World w("ZAM_Overtaking-1_1_T-1");
  w.scenario.obstacles.clear();
  w.scenario.traffic_signs.clear();
  const std::vector<ff::planner::Point2> road = straight_then_curve();
  w.frame.emplace(ff::planner::fit_reference_path(road, {.tolerance = 0.05}).path);
  auto problem = w.scenario.planning_problems.front();
  ff::planner::GoalState& goal = problem.goals.front();
  goal.lanelets.clear();
  goal.position.front().center = road.back();
  goal.position.front().length = 4.0;
  goal.time_step = ff::planner::Interval{110, 150};
  ff::planner::BehaviorSettings settings;
  settings.stop_at_route_end = false;
  const ff::planner::BehaviorPlanner bp(w.scenario, problem, w.route, *w.frame, 20.0, 25.0, 4.508, 1.61, {}, settings,
                                        0.155);
  ASSERT_TRUE(bp.goal_s().has_value());
  const double on_curve = std::sqrt(settings.lateral_acceleration_max * 20.0);
  const double curve_length = *bp.goal_s() - 100.0;  // the fit rounds the junction over a few metres
  const double expected = 100.0 / (12.0 - curve_length / on_curve);
  const auto d = bp.decide(0, at(0.0, 16.0));  // faster than the pace: no speed-up loss
  EXPECT_EQ(d.reason, SpeedReason::goal_window);
  EXPECT_NEAR(d.target, expected, 0.03 * expected);  // measured: 0.5 % below (the rounded junction)
  EXPECT_GT(d.target, 1.1 * *bp.goal_s() / 12.0);
}

TEST(Behavior, WaitsInsideALaneletGoalEnteredBeforeItsWindow) {
  // A lanelet goal (the route's last lanelet) whose window opens at step 300: an ego in its middle at step 50 slows
  // so as to be still inside (goal_hold_margin before its end) when the window opens; before, only goals with a
  // shape had a region to wait in, and the ego drove through a lanelet goal early (DEU_Flensburg-22_1, -33_1).
  World w("ZAM_Overtaking-1_1_T-1");
  w.scenario.obstacles.clear();
  auto problem = w.scenario.planning_problems.front();
  ff::planner::GoalState& goal = problem.goals.front();
  goal.position.clear();
  goal.lanelets = {w.route.lanelets.back()};
  goal.time_step = ff::planner::Interval{300, 400};
  ff::planner::BehaviorSettings settings;
  const ff::planner::BehaviorPlanner bp(w.scenario, problem, w.route, *w.frame, 20.0, 25.0, 4.508, 1.61, {}, settings);
  const ff::planner::Lanelet* lane = w.scenario.lanelet(goal.lanelets.front());
  ASSERT_NE(lane, nullptr);
  double s_lo = INFINITY, s_hi = -INFINITY;
  for (const auto* bound : {&lane->left, &lane->right})
    for (const auto& q : *bound) {
      const auto p = w.frame->project(q);
      s_lo = std::min(s_lo, p.s), s_hi = std::max(s_hi, p.s);
    }
  const double inside = 0.5 * (s_lo + s_hi);
  const auto d = bp.decide(50, at(inside, 10.0));
  EXPECT_EQ(d.reason, SpeedReason::goal_window);
  const double hold = (s_hi - inside - settings.goal_hold_margin) / (250 * w.scenario.dt);
  ASSERT_LT(hold, 20.0);  // below cruise: the hold decides
  EXPECT_NEAR(d.target, hold, 1e-6);
  // Once the window is open, no hold: the ego may drive on (the run ends there).
  EXPECT_NE(bp.decide(300, at(inside, 10.0)).reason, SpeedReason::route_end);
}

TEST(Behavior, TheWindowsPaceAimsAtTheMiddleOfALaneletGoal) {
  // A lanelet goal whose window opens at step 300: from s = 15 at 13 m/s the pace aims at
  // the lanelet's middle (goal_aim_fraction 0.5, less half the hold margin) at 30 + 2 - 1 s, not at its entry:
  // ZAM_Tjunction-1_* crawled 25 m in 14.6 s to the entry of a long lanelet goal across a junction and was hit or
  // late there. With the fraction 0 it aims at the entry, as before.
  World w("ZAM_Overtaking-1_1_T-1");
  w.scenario.obstacles.clear();
  w.scenario.traffic_signs.clear();
  // The goal: a lanelet over x in [200, 400] of the lane (the route's one lanelet runs from 0 to 600).
  ff::planner::Lanelet goal_lane;
  goal_lane.id = 99;
  for (double x = 200.0; x <= 400.0; x += 10.0)
    goal_lane.left.push_back({x, 3.5}), goal_lane.right.push_back({x, 0.0}), goal_lane.center.push_back({x, 1.75});
  w.scenario.lanelets.push_back(goal_lane);
  auto problem = w.scenario.planning_problems.front();
  ff::planner::GoalState& goal = problem.goals.front();
  goal.position.clear();
  goal.lanelets = {99};
  goal.time_step = ff::planner::Interval{300, 400};
  const double s_lo = w.frame->project({200.0, 1.75}).s, s_hi = w.frame->project({400.0, 1.75}).s;
  ff::planner::BehaviorSettings settings;
  const ff::planner::BehaviorPlanner middle(w.scenario, problem, w.route, *w.frame, 20.0, 25.0, 4.508, 1.61, {}, settings);
  const double aim = s_lo + 0.5 * (s_hi - settings.goal_hold_margin - s_lo);
  const auto d = middle.decide(0, at(15.0, 13.0));
  EXPECT_EQ(d.reason, SpeedReason::goal_window);
  // Slower than the ego's 13 m/s: no speed-up loss, the pace is the distance over the time (to the search's 1e-3).
  EXPECT_NEAR(d.target, (aim - 15.0) / 31.0, 2e-3);
  settings.goal_aim_fraction = 0.0;
  const ff::planner::BehaviorPlanner entry(w.scenario, problem, w.route, *w.frame, 20.0, 25.0, 4.508, 1.61, {}, settings);
  ASSERT_TRUE(entry.goal_s().has_value());
  EXPECT_NEAR(*entry.goal_s(), s_lo, 1e-6);  // the lanelet's first centre-line point
  const auto e = entry.decide(0, at(15.0, 13.0));
  EXPECT_EQ(e.reason, SpeedReason::goal_window);
  EXPECT_NEAR(e.target, (s_lo - 15.0) / 31.0, 2e-3);
  EXPECT_GT(d.target, e.target + 1.0);
}

TEST(Behavior, ApproachesASmallGoalBoxBesideTheReference) {
  // A recorded-highway goal: a car-sized box whose centre lies 1.15 m right of the lane's centre line, entered at
  // 15..18 m/s.
  World w("ZAM_Overtaking-1_1_T-1");
  auto& goal = w.scenario.planning_problems.front().goals.front();
  ff::planner::Shape box;
  box.kind = ff::planner::Shape::Kind::rectangle;
  box.length = 2.0, box.width = 1.8, box.center = {100.0, 1.75 - 1.15};
  goal.position = {box};
  goal.time_step.reset();
  goal.velocity = ff::planner::Interval{15.0, 18.0};
  ff::planner::BehaviorSettings settings;
  settings.overtake = false;
  const auto bp = w.planner(settings);
  // Far ahead (more than 5 s at the current speed and 20 m): nothing to aim at yet.
  EXPECT_FALSE(bp.decide(0, at(20.0, 13.0)).lateral_target.has_value());
  // Within reach: the box's centre across the path, and the goal's speed instead of the leader's pace (step 20:
  // the leader, 13 m/s, is at x = 71, 11.5 m ahead bumper to bumper; following alone would ask for 11.65 m/s).
  const auto near = bp.decide(20, at(55.0, 13.0));
  ASSERT_TRUE(near.lateral_target.has_value());
  EXPECT_NEAR(*near.lateral_target, -1.15, 0.02);
  ASSERT_TRUE(near.leader.has_value());
  EXPECT_EQ(near.reason, SpeedReason::goal_approach);
  EXPECT_NEAR(near.target, 15.75, 1e-9);  // lo + min(1, a quarter of the interval)
  // Closer to the leader than the standstill gap: following wins.
  const auto close = bp.decide(20, at(64.0, 13.0));
  EXPECT_EQ(close.reason, SpeedReason::following);
  EXPECT_LT(close.target, 13.0);
  // Past the box: no target any more.
  EXPECT_FALSE(bp.decide(20, at(102.0, 13.0)).lateral_target.has_value());
  // A box the reference runs through: no lateral target, only the speed.
  box.center = {100.0, 1.75 - 0.2};
  goal.position = {box};
  const auto centred = w.planner(settings).decide(20, at(55.0, 13.0));
  EXPECT_FALSE(centred.lateral_target.has_value());
  EXPECT_EQ(centred.reason, SpeedReason::goal_approach);
}

TEST(Behavior, DoesNotStopForTheRouteEndBeforeTheGoal) {
  // The map ends 4 m after the goal (recorded highways): the goal is passed at speed, the route's end is stopped
  // for only once the goal lies behind.
  World w("ZAM_Overtaking-1_1_T-1");
  w.scenario.obstacles.clear();
  auto& goal = w.scenario.planning_problems.front().goals.front();
  goal.position.front().center = {595.0, 1.75};
  goal.position.front().length = 2.0;
  goal.time_step.reset();
  const auto bp = w.planner();
  EXPECT_EQ(bp.decide(0, at(560.0, 15.0)).reason, SpeedReason::cruise);
  EXPECT_EQ(bp.decide(0, at(597.0, 15.0)).reason, SpeedReason::route_end);
}

TEST(Behavior, KeepsTheSpeedLimitOfTheLaneletItIsOn) {
  // The cruise speed is the route's highest limit; a lanelet with a lower one is driven at that one.
  World w("ZAM_Overtaking-1_1_T-1");
  w.scenario.obstacles.clear();
  for (auto& l : w.scenario.lanelets)
    if (l.id == 1) l.speed_limit = 8.0;
  const auto d = w.planner().decide(0, at(15.0, 13.0));
  EXPECT_EQ(d.reason, SpeedReason::speed_limit);
  EXPECT_DOUBLE_EQ(d.target, 8.0);
}

TEST(Behavior, DoesNotWaitForeverBetweenStandingObstacles) {
  // A car stands in the ego's lane and another one beside it in the left lane: no traffic will clear the passing
  // lane, so no stop is forced (the collision check judges the gap between them); a moving car there is waited for.
  World w("ZAM_Overtaking-1_1_T-1");
  ff::planner::Obstacle parked;
  parked.role = ff::planner::Obstacle::Role::static_obstacle, parked.type = "parkedVehicle";
  ff::planner::Shape box;
  box.kind = ff::planner::Shape::Kind::rectangle, box.length = 4.5, box.width = 1.8;
  parked.shape = {box};
  ff::planner::State at_rest;
  at_rest.position = {60.0, 1.75 - 0.6};
  parked.initial = at_rest, parked.id = 201;
  ff::planner::Obstacle beside = parked;
  beside.id = 202, beside.initial->position = {60.0, 5.25 + 0.6};
  w.scenario.obstacles = {parked, beside};
  const auto d = w.planner().decide(0, at(30.0, 10.0));
  ASSERT_TRUE(d.leader.has_value());
  EXPECT_EQ(*d.leader, 201);
  EXPECT_EQ(d.reason, SpeedReason::overtaking) << ff::planner::speed_reason_name(d.reason);
  // The one beside it moving towards the ego (an oncoming car in the left lane): wait.
  auto& moving = w.scenario.obstacles[1];
  moving.role = ff::planner::Obstacle::Role::dynamic_obstacle, moving.type = "car";
  moving.prediction = ff::planner::Obstacle::Prediction::trajectory;
  moving.initial->velocity = 10.0, moving.initial->orientation = 3.14159;
  for (int k = 1; k <= 100; ++k) {
    ff::planner::State st = *moving.initial;
    st.time_step = k, st.position.x = 60.0 - 1.0 * k;
    moving.trajectory.push_back(st);
  }
  const auto wait = w.planner().decide(0, at(30.0, 10.0));
  EXPECT_EQ(wait.reason, SpeedReason::following) << ff::planner::speed_reason_name(wait.reason);
}

}  // namespace
