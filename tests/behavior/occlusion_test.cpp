// Occlusion-aware planning: the visible area against the shadow geometry, phantom pedestrians behind a parked car
// and a phantom vehicle behind a building at a crossing, the speed cap's closed form, and the closed loop passing
// a parked car slower with it on.

#include "fastfrenet/behavior/occlusion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/simulation/closed_loop.hpp"
#include "fixtures/road.hpp"

namespace ff = fastfrenet;
using ff::planner::Point2;

namespace {

std::vector<Point2> box(double cx, double cy, double length, double width) {
  return {{cx - 0.5 * length, cy - 0.5 * width}, {cx + 0.5 * length, cy - 0.5 * width},
          {cx + 0.5 * length, cy + 0.5 * width}, {cx - 0.5 * length, cy + 0.5 * width}};
}

Point2 polar(double r, double degrees) {
  const double a = degrees * std::numbers::pi / 180.0;
  return {r * std::cos(a), r * std::sin(a)};
}

TEST(Occlusion, TheVisibleAreaEndsInTheShadowOfABox) {
  // A 2 m x 2 m box centred 10 m ahead: its shadow spans +-atan(1 / 9) = +-6.34 degrees behind its near face.
  const std::vector<std::vector<Point2>> blockers{box(10.0, 0.0, 2.0, 2.0)};
  const ff::planner::VisibleArea seen({0.0, 0.0}, blockers, 60.0, 720);
  EXPECT_TRUE(seen.visible({5.0, 0.0}));
  EXPECT_FALSE(seen.visible({20.0, 0.0}));
  EXPECT_FALSE(seen.visible(polar(20.0, 6.0)));
  EXPECT_FALSE(seen.visible(polar(20.0, -6.0)));
  EXPECT_TRUE(seen.visible(polar(20.0, 6.8)));
  EXPECT_TRUE(seen.visible(polar(20.0, -6.8)));
  EXPECT_TRUE(seen.visible(polar(8.9, 3.0)));   // in front of the box
  EXPECT_FALSE(seen.visible(polar(9.5, 3.0)));  // inside it
  EXPECT_TRUE(seen.inside_blocker({10.0, 0.5}));
  EXPECT_FALSE(seen.inside_blocker({20.0, 0.0}));
  EXPECT_FALSE(seen.visible({-61.0, 0.0}));     // beyond the range
  EXPECT_FALSE(seen.in_range({-61.0, 0.0}));
  EXPECT_TRUE(seen.visible({-59.0, 0.0}));
  EXPECT_EQ(seen.outline().size(), 720u);
  // A blocker around the sensor itself (the ego's own box) hides nothing.
  const std::vector<std::vector<Point2>> own{box(0.0, 0.0, 4.5, 1.8)};
  EXPECT_TRUE(ff::planner::VisibleArea({0.0, 0.0}, own, 60.0, 720).visible({30.0, 0.0}));
}

/// A straight frame along +x (y = 0) from the origin: s = x.
ff::planner::CurvilinearFrame straight_frame() {
  const std::vector<Point2> line{{0.0, 0.0}, {200.0, 0.0}};
  return ff::planner::CurvilinearFrame(ff::planner::ReferencePath::from_polyline(line, 0.5));
}

TEST(Occlusion, APedestrianMayStepOutFromBehindAParkedCar) {
  const auto frame = straight_frame();
  ff::planner::Scenario empty;
  ff::kernels::FrenetState ego{};
  ff::planner::OcclusionSettings st;
  st.enabled = true;
  const ff::planner::UncertaintyModel u;
  const std::vector<ff::planner::ElementId> route;
  const std::vector<std::vector<Point2>> parked{box(20.0, 3.5, 4.5, 1.8)};  // left of the lane
  const ff::planner::VisibleArea seen({0.0, 0.0}, parked, st.sensor_range, st.rays);
  const auto phantoms = ff::planner::phantom_road_users(empty, frame, route, ego, seen, st, 31, 0.1, u);
  ASSERT_EQ(phantoms.size(), 1u) << "one pedestrian, on the left; the right side is in plain view";
  const auto& p = phantoms[0];
  EXPECT_EQ(p.prediction.type, "pedestrian");
  EXPECT_TRUE(p.prediction.vulnerable);
  EXPECT_GE(p.prediction.id, ff::planner::kPhantomIdBase);
  // Just behind the car (its rear at x = 17.75), beside it, where the car hides it.
  EXPECT_GT(p.conflict_s, 17.75);
  EXPECT_LT(p.conflict_s, 30.0);
  ASSERT_EQ(p.prediction.states.size(), 31u);
  const auto& s0 = *p.prediction.states[0];
  EXPECT_FALSE(seen.visible(s0.position));
  EXPECT_FALSE(seen.inside_blocker(s0.position));
  EXPECT_NEAR(s0.position.y, p.distance, 1e-9);
  // It walks across the lane at 1.5 m/s.
  EXPECT_NEAR(p.prediction.states[10]->position.y, s0.position.y - 1.5, 1e-9);
  EXPECT_NEAR(p.prediction.states[10]->position.x, s0.position.x, 1e-9);
  EXPECT_GT(p.prediction.states[10]->cov_xx, s0.cov_xx);
  // Nothing hides anything: no phantom.
  const ff::planner::VisibleArea open({0.0, 0.0}, {}, st.sensor_range, st.rays);
  EXPECT_TRUE(ff::planner::phantom_road_users(empty, frame, route, ego, open, st, 31, 0.1, u).empty());
}

TEST(Occlusion, AVehicleMayComeFromBehindABuildingAtACrossing) {
  // The route runs along y = 0; lanelet 2 crosses it at x = 30 going up (+y); a building stands at the corner
  // (x 15..25, y -25..-5) and hides the crossing lane's lower part from the ego at the origin.
  ff::planner::Scenario s;
  s.dt = 0.1;
  ff::planner::Lanelet route_lane;
  route_lane.id = 1;
  route_lane.center = {{-10.0, 0.0}, {200.0, 0.0}};
  route_lane.left = {{-10.0, 1.75}, {200.0, 1.75}}, route_lane.right = {{-10.0, -1.75}, {200.0, -1.75}};
  ff::planner::Lanelet crossing;
  crossing.id = 2;
  for (double y = -60.0; y <= 60.0; y += 5.0) {
    crossing.center.push_back({30.0, y});
    crossing.left.push_back({28.25, y}), crossing.right.push_back({31.75, y});
  }
  s.lanelets = {route_lane, crossing};
  const auto frame = straight_frame();
  const std::vector<ff::planner::ElementId> route{1};
  ff::planner::OcclusionSettings st;
  st.enabled = true, st.pedestrians = false;
  const ff::planner::UncertaintyModel u;
  ff::kernels::FrenetState ego{};
  const std::vector<std::vector<Point2>> building{box(20.0, -15.0, 10.0, 20.0)};
  const ff::planner::VisibleArea seen({0.0, 0.0}, building, st.sensor_range, st.rays);
  const auto phantoms = ff::planner::phantom_road_users(s, frame, route, ego, seen, st, 31, 0.1, u);
  ASSERT_EQ(phantoms.size(), 1u);
  const auto& p = phantoms[0];
  EXPECT_EQ(p.prediction.type, "car");
  EXPECT_NEAR(p.conflict_s, 30.0, 1e-6);
  const auto& s0 = *p.prediction.states[0];
  EXPECT_NEAR(s0.position.x, 30.0, 1e-9);
  EXPECT_LT(s0.position.y, -3.0);  // below the ray over the building's near top corner (25, -5): y < -6
  EXPECT_GT(s0.position.y, -12.0);
  EXPECT_FALSE(seen.visible(s0.position));
  EXPECT_TRUE(seen.visible({30.0, s0.position.y + 1.0}));  // the first hidden point upstream of the conflict
  EXPECT_NEAR(p.distance, -s0.position.y, 1e-9);
  EXPECT_NEAR(s0.orientation, 0.5 * std::numbers::pi, 1e-9);
  EXPECT_NEAR(p.prediction.states[10]->position.y, s0.position.y + st.vehicle_speed * 1.0, 1e-9);  // 1 s later
  // Without the building the lane is seen clear for 40 m upstream: no phantom.
  const ff::planner::VisibleArea open({0.0, 0.0}, {}, st.sensor_range, st.rays);
  EXPECT_TRUE(ff::planner::phantom_road_users(s, frame, route, ego, open, st, 31, 0.1, u).empty());
  // The ego past the crossing: nothing ahead conflicts.
  ego.s = 40.0;
  EXPECT_TRUE(ff::planner::phantom_road_users(s, frame, route, ego, seen, st, 31, 0.1, u).empty());
}

TEST(Occlusion, TheSpeedCapStopsBeforeTheConflictWhenThePhantomCouldBeFirst) {
  ff::planner::OcclusionSettings st;
  ff::planner::Phantom p;
  p.prediction.length = 0.8, p.prediction.width = 0.8;
  p.conflict_s = 30.0, p.distance = 5.0, p.speed = 1.5;
  const double hl = 2.25, hw = 0.9;
  // It could be in the ego's way after (5 - 0.9 - 0.4) / 1.5 = 2.47 s; at 10 m/s the ego is past after 3.27 s.
  const double room = 30.0 - hl - 0.4 - st.margin;
  EXPECT_NEAR(ff::planner::occlusion_speed_cap(std::span(&p, 1), 0.0, 10.0, hl, hw, st), std::sqrt(2.0 * 3.0 * room), 1e-12);
  // At 25 m/s the ego is past after 1.31 s, before it could arrive less the 1 s margin (1.47 s): no cap.
  EXPECT_TRUE(std::isinf(ff::planner::occlusion_speed_cap(std::span(&p, 1), 0.0, 25.0, hl, hw, st)));
  // A phantom far from the path (30 m to walk) constrains nothing; one behind the ego neither.
  p.distance = 30.0;
  EXPECT_TRUE(std::isinf(ff::planner::occlusion_speed_cap(std::span(&p, 1), 0.0, 10.0, hl, hw, st)));
  p.distance = 5.0;
  EXPECT_TRUE(std::isinf(ff::planner::occlusion_speed_cap(std::span(&p, 1), 40.0, 10.0, hl, hw, st)));
  // Closer than the margin: stop.
  EXPECT_DOUBLE_EQ(ff::planner::occlusion_speed_cap(std::span(&p, 1), 27.0, 1.0, hl, hw, st), 0.0);
}

TEST(Occlusion, BadSettingsAreNamed) {
  ff::planner::OcclusionSettings st;
  st.sensor_range = -1.0;
  EXPECT_THROW(ff::planner::validate(st), ff::InvalidInput);
  st = {};
  st.pedestrian_min_offset = 7.0;
  try {
    ff::planner::validate(st);
    ADD_FAILURE() << "accepted min > max";
  } catch (const ff::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("pedestrian offsets"), std::string::npos) << e.what();
  }
}

/// A straight 300 m lane (y 0 .. 3.5) with a car parked beside it on the right at x = 80 (on the kerb, off the
/// lanelet); the ego starts at x = 5 at 13 m/s; the goal is the last 50 m.
ff::planner::Scenario parked_car_street() {
  ff::planner::Scenario s;
  s.dt = 0.1;
  s.lanelets = ff::test::straight_lane(1, {0, 50, 100, 150, 200, 250, 300}, 0.0);
  ff::planner::Obstacle car;
  car.id = 20, car.role = ff::planner::Obstacle::Role::static_obstacle, car.type = "parkedVehicle";
  ff::planner::Shape shape;
  shape.kind = ff::planner::Shape::Kind::rectangle, shape.length = 4.5, shape.width = 1.8;
  car.shape = {shape};
  car.initial = ff::planner::State{};
  car.initial->position = {80.0, -1.2};
  s.obstacles = {car};
  ff::planner::PlanningProblem p;
  p.id = 1;
  p.initial.position = {5.0, 1.75}, p.initial.velocity = 13.0;
  p.goals.resize(1);
  p.goals[0].lanelets = {6};
  p.goals[0].time_step = ff::planner::Interval{0, 400};
  s.planning_problems = {p};
  return s;
}

TEST(Occlusion, TheClosedLoopPassesAParkedCarSlowerWhereAPedestrianCouldHide) {
  const auto s = parked_car_street();
  auto cfg = ff::planner::PlannerConfig::defaults();
  const auto plain = ff::planner::simulate(s, s.planning_problems[0], cfg);
  cfg.occlusion.enabled = true;
  const auto aware = ff::planner::simulate(s, s.planning_problems[0], cfg);
  for (const auto* r : {&plain, &aware})
    EXPECT_EQ(r->status, ff::planner::AgentStatus::goal_reached) << r->message;
  auto speed_at = [](const ff::planner::SimulationResult& r, double x) {
    for (const auto& st : r.ego)
      if (st.position.x >= x) return st.velocity;
    return -1.0;
  };
  std::size_t capped = 0, with_phantoms = 0;
  for (const auto& c : aware.cycles) capped += c.speed_reason == ff::planner::SpeedReason::occlusion, with_phantoms += c.phantoms > 0;
  for (const auto& c : plain.cycles) EXPECT_EQ(c.phantoms, 0u);
  const double v_plain = speed_at(plain, 78.0), v_aware = speed_at(aware, 78.0);
  std::printf("passing the parked car: %.2f m/s without, %.2f m/s with occlusion-awareness (%zu cycles capped, %zu with "
              "phantoms); goal at step %d / %d\n", v_plain, v_aware, capped, with_phantoms, plain.final_step, aware.final_step);
  EXPECT_GT(capped, 0u);
  EXPECT_GT(with_phantoms, capped);
  EXPECT_LT(v_aware, v_plain - 2.0);
  EXPECT_GT(speed_at(aware, 150.0), v_aware + 2.0) << "back to speed once past";
}

}  // namespace
