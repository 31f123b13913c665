// Road compliance: the edge of the drivable lanelets on the project's test scenario, a curved road, and the maps
// of the shared CommonRoad scenarios (their route centre lines are on the road, a path across the verge is not).

#include "fastfrenet/funnel/road_boundary.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <numbers>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/scenario/routing.hpp"
#include "fixtures/scenario.hpp"
#include "fixtures/shared_scenarios.hpp"

namespace ff = fastfrenet;
using ff::planner::Point2;

namespace {

struct Path {
  std::vector<double> x, y, heading;
  void add(double px, double py, double h) { x.push_back(px), y.push_back(py), heading.push_back(h); }
  ff::planner::PoseSequence poses(double hl = 2.25, double hw = 0.9) const { return {x, y, heading, hl, hw}; }
};

/// Straight from (x0, y0) to (x1, y1) in n points.
Path line(double x0, double y0, double x1, double y1, std::size_t n = 31) {
  Path p;
  const double h = std::atan2(y1 - y0, x1 - x0);
  for (std::size_t i = 0; i < n; ++i) {
    const double f = static_cast<double>(i) / static_cast<double>(n - 1);
    p.add(x0 + f * (x1 - x0), y0 + f * (y1 - y0), h);
  }
  return p;
}

TEST(RoadBoundary, TestScenarioEdgesAndOpenEnds) {
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  const auto rb = ff::planner::RoadBoundary::from_scenario(s);
  double total = 0.0;
  for (const auto& [a, b] : rb.segments()) total += std::hypot(b.x - a.x, b.y - a.y);
  // Edges: lanelet 1's right bound, lanelet 2's left bound (50 m each), lanelet 3's two bounds (30 m each); the
  // bound between lanelets 1 and 2 and every lanelet start and end edge are not road edge.
  EXPECT_NEAR(total, 160.0, 1e-9);
  EXPECT_TRUE(rb.on_road({10, 1}));
  EXPECT_FALSE(rb.on_road({10, -1}));
  EXPECT_FALSE(rb.first_violation(line(5, 1.75, 75, 1.75).poses()).has_value()) << "along lanelets 1 and 3";
  // Lane change across the internal bound between lanelets 1 and 2.
  Path change;
  for (int i = 0; i <= 30; ++i) {
    const double f = i / 30.0, sm = f * f * (3 - 2 * f);
    change.add(5 + 40 * f, 1.75 + 3.5 * sm, std::atan2(3.5 * 6 * f * (1 - f), 40.0));
  }
  EXPECT_FALSE(rb.first_violation(change.poses()).has_value());
  // Across the verge: leaves through lanelet 1's right bound.
  const auto verge = rb.first_violation(line(10, 1.75, 30, -6).poses());
  ASSERT_TRUE(verge.has_value());
  EXPECT_LE(*verge, 1u);  // the rotated box corner reaches y = 0 within the first interval or the next
  // Starting partly off the road (the box reaches y = -0.6), and entirely off it.
  EXPECT_EQ(rb.first_violation(line(10, 0.3, 30, 0.3).poses()), std::optional<std::size_t>(0));
  EXPECT_EQ(rb.first_violation(line(10, -5, 30, -5).poses()), std::optional<std::size_t>(0));
  // Out through lanelet 2's open end (no successor, the map ends there): allowed, as CommonRoad's open lane ends.
  EXPECT_FALSE(rb.first_violation(line(30, 5.25, 70, 5.25).poses()).has_value());
}

TEST(RoadBoundary, LeavingACurvedRoad) {
  // A quarter circle lanelet, radius 50 m (centre line), 3.5 m wide, turning left; a straight path from its start
  // along the initial heading leaves it through the outer (right) bound.
  ff::planner::Scenario s;
  ff::planner::Lanelet l;
  l.id = 1;
  for (int i = 0; i <= 60; ++i) {
    const double a = 0.5 * std::numbers::pi * i / 60.0;
    l.left.push_back({(50 - 1.75) * std::sin(a), 50 - (50 - 1.75) * std::cos(a)});
    l.right.push_back({(50 + 1.75) * std::sin(a), 50 - (50 + 1.75) * std::cos(a)});
    l.center.push_back({50 * std::sin(a), 50 - 50 * std::cos(a)});
  }
  s.lanelets.push_back(l);
  const auto rb = ff::planner::RoadBoundary::from_scenario(s);
  Path arc;
  for (int i = 0; i <= 30; ++i) {
    const double a = 0.5 * i / 30.0;  // 25 m of the curve
    arc.add(50 * std::sin(a), 50 - 50 * std::cos(a), a);
  }
  EXPECT_FALSE(rb.first_violation(arc.poses()).has_value()) << "following the curve";
  const auto straight = rb.first_violation(line(0, 0, 30, 0).poses());
  ASSERT_TRUE(straight.has_value());
  // The outer bound is at y = 50 - 51.75 cos(a), x = 51.75 sin(a): the front right corner (y = -0.9) meets it at
  // x = 9.34, with the centre at x = 7.09, i.e. in interval 7.
  EXPECT_EQ(*straight, 7u);
}

TEST(RoadBoundary, LeavesRoadIsWhetherThereIsAFirstViolation) {
  // leaves_road tests the hinted interval, then the others from the last one back (the emergency choice needs the
  // verdict only): the same verdict as first_violation on straight lines across the test scenario's two lanes and verges, from every start
  // and to every end of a grid, both directions, and on one-pose sequences.
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  const auto rb = ff::planner::RoadBoundary::from_scenario(s);
  std::size_t leaving = 0, staying = 0, hint = 1000;
  for (double y0 = -3.0; y0 <= 10.0; y0 += 1.3)
    for (double y1 = -3.0; y1 <= 10.0; y1 += 1.3)
      for (double x0 : {-5.0, 5.0, 45.0})
        for (double length : {5.0, 30.0, 60.0})
          for (std::size_t n : {std::size_t{1}, std::size_t{2}, std::size_t{31}}) {
            Path p;
            if (n == 1) p.add(x0, y0, 0.0);
            else p = line(x0, y0, x0 + length, y1, n);
            const bool first = rb.first_violation(p.poses()).has_value();
            ASSERT_EQ(rb.leaves_road(p.poses()), first) << x0 << " " << y0 << " -> " << x0 + length << " " << y1 << ", " << n;
            // With the hint the search carries from one candidate to the next (any value, stale or out of range).
            ASSERT_EQ(rb.leaves_road(p.poses(), &hint), first) << x0 << " " << y0 << " -> " << x0 + length << " " << y1;
            ++(first ? leaving : staying);
          }
  EXPECT_GT(leaving, 100u);
  EXPECT_GT(staying, 50u);
}

TEST(RoadBoundary, RejectsAScenarioWithoutDrivableLanelets) {
  ff::planner::Scenario s;
  EXPECT_THROW(ff::planner::RoadBoundary::from_scenario(s), ff::InvalidInput);
}

TEST(RoadBoundarySweep, SharedRouteCentreLinesAreOnTheRoadAndTheVergeIsNot) {
  if (!ff::test::have_shared_scenarios()) GTEST_SKIP() << "no shared scenarios at " << FASTFRENET_SHARED_SCENARIOS;
  std::size_t routes = 0, accepted = 0, verge_rejected = 0;
  std::vector<std::string> verge_kept;
  ff::test::for_each_shared_scenario([&](const std::string& name, const ff::planner::Scenario& s) {
    if (s.lanelets.empty()) return;
    const auto rb = ff::planner::RoadBoundary::from_scenario(s);
    for (const auto& p : s.planning_problems) {
      const auto route = ff::planner::plan_route(s, p);
      if (!route || route->centre_line.size() < 2) continue;
      ++routes;
      // The centre line as poses (a small box: lanes are narrow at junction corners).
      const auto& c = route->centre_line;
      Path along;
      for (std::size_t i = 0; i + 1 < c.size(); ++i) along.add(c[i].x, c[i].y, std::atan2(c[i + 1].y - c[i].y, c[i + 1].x - c[i].x));
      const auto v = rb.first_violation(along.poses(0.4, 0.3));
      accepted += !v.has_value();
      if (v) std::printf("  %s problem %lld: centre line meets the road edge in interval %zu of %zu\n", name.c_str(),
                         static_cast<long long>(p.id), *v, along.x.size());
      // Across the verge: 80 m at right angles from the route's start.
      const double h = along.heading[0];
      const Path verge = line(c[0].x, c[0].y, c[0].x + 80 * std::cos(h - std::numbers::pi / 2),
                              c[0].y + 80 * std::sin(h - std::numbers::pi / 2), 161);
      const bool rejected = rb.first_violation(verge.poses(0.4, 0.3)).has_value();
      verge_rejected += rejected;
      if (!rejected) verge_kept.push_back(name + " #" + std::to_string(p.id));
    }
  });
  std::printf("road boundary on shared maps: %zu routes, centre line on the road %zu, verge rejected %zu\n", routes,
              accepted, verge_rejected);
  EXPECT_GT(routes, 280u);
  EXPECT_EQ(accepted, routes);  // every route's centre line lies on the road
  // The routes whose 80 m line to the right of the start never leaves the road, by name (measured: five US-101
  // problems of two multi-lane maps; a new one here means the boundary lost an edge).
  std::sort(verge_kept.begin(), verge_kept.end());
  const std::vector<std::string> known = {"USA_US101-3_3_S-1.xml #396", "USA_US101-3_3_T-1.xml #396",
                                          "USA_US101-3_4_T-1.xml #396", "USA_US101-4_2_T-1.xml #458",
                                          "USA_US101-4_3_T-1.xml #458"};
  EXPECT_EQ(verge_kept, known);
}

}  // namespace
