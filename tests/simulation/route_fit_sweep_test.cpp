// Fits the route centre lines of all shared CommonRoad scenarios (reader -> route -> smoothing spline -> frame)
// and checks what the reference-path issue asks of them: bounded curvature, a usable frame, projections back.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "fastfrenet/frame/curvilinear_frame.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/frame/spline_fit.hpp"
#include "fastfrenet/scenario/routing.hpp"
#include "fastfrenet/simulation/closed_loop.hpp"
#include "fastfrenet/simulation/road_fit.hpp"
#include "fixtures/shared_scenarios.hpp"

namespace ff = fastfrenet;

namespace {

TEST(RouteFitSweep, SharedScenarioCentreLinesFitWithBoundedCurvature) {
  if (!ff::test::have_shared_scenarios()) GTEST_SKIP() << "no shared scenarios at " << FASTFRENET_SHARED_SCENARIOS;
  std::size_t routes = 0, fitted = 0, within = 0, bounded = 0;
  double worst_kappa = 0.0;
  ff::test::for_each_shared_scenario([&](const std::string& name, const ff::planner::Scenario& s) {
    for (const auto& p : s.planning_problems) {
      const auto route = ff::planner::plan_route(s, p);
      if (!route || route->centre_line.size() < 2) continue;
      ++routes;
      SCOPED_TRACE(name + " problem " + std::to_string(p.id));
      const auto fit = ff::planner::fit_reference_path(route->centre_line, ff::planner::PlannerConfig::defaults().fit);
      ++fitted;
      within += fit.within_tolerance;
      double kmax = 0.0;
      for (double k : fit.path.kappa()) kmax = std::max(kmax, std::abs(k));
      worst_kappa = std::max(worst_kappa, kmax);
      // Road centre lines turn at most ~0.5 1/m; larger values mark kinks in the map or in how the route joins
      // lanelets (listed; the known ones are in the closing note of the reference-path issue).
      if (kmax > 1.0) std::printf("  %s problem %lld: |kappa| up to %.2f 1/m\n", name.c_str(),
                                  static_cast<long long>(p.id), kmax);
      bounded += kmax <= 1.0;
      // The frame works on it: the centre-line points project back within the fit's deviation.
      const ff::planner::CurvilinearFrame frame(fit.path);
      const auto mid = route->centre_line[route->centre_line.size() / 2];
      const auto pr = frame.project(mid);
      EXPECT_TRUE(pr.in_range);
      EXPECT_LE(std::abs(pr.d), fit.max_deviation + 1e-4);  // the frame's tables vs the spline: ~1e-5 m
    }
  });
  std::printf("route centre lines: %zu routes, %zu fitted, %zu within tolerance, %zu with |kappa| <= 1/m, largest %.3f\n",
              routes, fitted, within, bounded, worst_kappa);
  EXPECT_GT(routes, 280u);
  EXPECT_EQ(within, routes);   // every fit meets its tolerance (measured: all 296)
  EXPECT_EQ(bounded, routes);  // and has |kappa| <= 1/m (largest 0.93)
}

TEST(RouteFitSweep, TheRoadFitLeavesLessOfEveryReferenceOffTheRoad) {
  // Every shared route's fitted centre line, moved where the KS body's box would leave the road (as the closed loop
  // does): per route, the knots where the box centred on the reference meets the road's edge never grow, and over
  // the set they fall; the moves stay within their bound.
  if (!ff::test::have_shared_scenarios()) GTEST_SKIP() << "no shared scenarios at " << FASTFRENET_SHARED_SCENARIOS;
  const auto cfg = ff::planner::PlannerConfig::defaults();
  const ff::planner::RoadFitBox box{.half_length = 0.5 * cfg.vehicle.length + 0.02,
                                    .half_width = 0.5 * cfg.vehicle.width + 0.02, .rear_axle_offset = cfg.vehicle.b};
  std::size_t routes = 0, moved = 0, before = 0, after = 0;
  ff::test::for_each_shared_scenario([&](const std::string& name, const ff::planner::Scenario& s) {
    std::optional<ff::planner::RoadBoundary> road;
    try {
      road.emplace(ff::planner::RoadBoundary::from_scenario(s));
    } catch (const ff::InvalidInput&) {
      return;  // no drivable lanelet (map-only and parser-test files)
    }
    for (const auto& p : s.planning_problems) {
      const auto route = ff::planner::plan_route(s, p);
      if (!route || route->centre_line.size() < 2) continue;
      SCOPED_TRACE(name + " problem " + std::to_string(p.id));
      const auto centre = ff::planner::fit_reference_path(route->centre_line, cfg.fit).path;
      const auto r = ff::planner::fit_reference_to_road(centre, *road, box, cfg.fit, cfg.road_fit);
      ++routes, moved += r.rounds > 0, before += r.off_road_before, after += r.off_road_after;
      EXPECT_LE(r.off_road_after, r.off_road_before);
      EXPECT_LE(r.largest_shift, cfg.road_fit.max_shift * cfg.road_fit.iterations);
      EXPECT_NEAR(r.path.length(), centre.length(), 0.02 * centre.length() + 1.0);
    }
  });
  std::printf("road fit: %zu routes, %zu moved, knots with the box off the road %zu -> %zu\n", routes, moved, before,
              after);
  EXPECT_GT(routes, 280u);
  EXPECT_LT(after, before);
}

}  // namespace
