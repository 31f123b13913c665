// Fits the route centre lines of all shared CommonRoad scenarios (reader -> route -> smoothing spline -> frame)
// and checks what the reference-path issue asks of them: bounded curvature, a usable frame, projections back.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "fastfrenet/frame/curvilinear_frame.hpp"
#include "fastfrenet/frame/spline_fit.hpp"
#include "fastfrenet/scenario/routing.hpp"
#include "fastfrenet/simulation/closed_loop.hpp"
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

}  // namespace
