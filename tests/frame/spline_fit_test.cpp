#include "fastfrenet/frame/spline_fit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/workload/reference_workload.hpp"

namespace ff = fastfrenet;
using ff::planner::fit_reference_path;
using ff::planner::Point2;

namespace {

std::vector<Point2> circle(double R, double arc, double step, double a0 = 0.0) {
  std::vector<Point2> p;
  for (double s = 0.0; s <= arc + 1e-9; s += step) p.push_back({R * std::sin(s / R + a0), R * (1 - std::cos(s / R + a0))});
  return p;
}

TEST(SplineFit, CircleSamplesGiveCurvatureOneOverR) {
  for (double R : {10.0, 25.0, 100.0}) {
    const auto fit = fit_reference_path(circle(R, 60.0, 0.5), {.tolerance = 1e-7});
    EXPECT_TRUE(fit.within_tolerance) << fit.max_deviation;
    EXPECT_NEAR(fit.path.length(), 60.0 * (1 - 0.25 / (24 * R * R)) + 0.25 / (24 * R * R) * 60.0, 1e-5);
    const auto& k = fit.path.kappa();
    // Within 1e-6 of 1/R and curvature derivative ~0 except at the very ends of the open fit, where the last
    // coefficients have the least data (measured up to 3e-5 on the last knot).
    for (std::size_t i = 2; i + 3 < k.size(); ++i) {
      EXPECT_NEAR(k[i], 1.0 / R, 1e-6) << "R " << R << " knot " << i;
      EXPECT_NEAR(fit.path.dkappa()[i], 0.0, 1e-5) << "R " << R << " knot " << i;
    }
    for (double v : k) EXPECT_NEAR(v, 1.0 / R, 1e-4);
  }
}

TEST(SplineFit, StraightLineHasZeroCurvatureAndExactLength) {
  const std::vector<Point2> pts{{0, 0}, {3, 1}, {3, 1}, {12, 4}};  // with a duplicate point
  const auto fit = fit_reference_path(pts, {.tolerance = 1e-6});
  EXPECT_NEAR(fit.path.length(), std::hypot(12.0, 4.0), 1e-6);  // the ends may move along the line by ~tolerance
  for (double k : fit.path.kappa()) EXPECT_NEAR(k, 0.0, 1e-9);
  for (double t : fit.path.theta()) EXPECT_NEAR(t, std::atan2(4.0, 12.0), 1e-9);
}

TEST(SplineFit, ClothoidCurvatureIsLinearInArcLength) {
  // kappa(s) = 0.002 s, points every 0.5 m by fine integration.
  std::vector<Point2> pts;
  double x = 0, y = 0;
  for (int i = 0; i <= 200; ++i) {
    pts.push_back({x, y});
    for (int j = 0; j < 100; ++j) {
      const double s = 0.5 * i + 0.005 * (j + 0.5);
      x += 0.005 * std::cos(0.001 * s * s);
      y += 0.005 * std::sin(0.001 * s * s);
    }
  }
  const auto fit = fit_reference_path(pts, {.tolerance = 1e-6});
  const auto& k = fit.path.kappa();
  for (std::size_t i = 4; i + 4 < k.size(); ++i) {
    const double s = fit.path.spacing() * static_cast<double>(i);
    EXPECT_NEAR(k[i], 0.002 * s, 2e-5) << i;
    EXPECT_NEAR(fit.path.dkappa()[i], 0.002, 2e-4) << i;
  }
}

TEST(SplineFit, NoisyCentreLineIsSmoothedWithinTheTolerance) {
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.03);
  std::vector<Point2> pts;
  for (int i = 0; i <= 400; ++i) pts.push_back({0.5 * i, 2.0 + noise(rng)});
  const auto fit = fit_reference_path(pts, {.tolerance = 0.1});
  EXPECT_TRUE(fit.within_tolerance);
  EXPECT_LE(fit.max_deviation, 0.1);
  // The raw points have second-difference curvature ~0.3 (3 cm noise every 0.5 m); the fit keeps 1 % of it.
  for (double k : fit.path.kappa()) EXPECT_LT(std::abs(k), 3e-3);
}

TEST(SplineFit, SharpCornerIsRoundedWithoutOscillation) {
  std::vector<Point2> pts;
  for (int i = 0; i <= 40; ++i) pts.push_back({0.5 * i, 0.0});
  for (int i = 1; i <= 40; ++i) pts.push_back({20.0, 0.5 * i});
  const auto fit = fit_reference_path(pts, {.tolerance = 0.5});
  EXPECT_TRUE(fit.within_tolerance);
  double k_max = 0.0, k_min = 0.0;
  for (double k : fit.path.kappa()) k_max = std::max(k_max, k), k_min = std::min(k_min, k);
  EXPECT_GT(k_max, 0.3);             // it does turn left
  EXPECT_LT(-k_min, 0.05 * k_max);   // bounded overshoot: no real right turn
  const double turn = fit.path.theta().back() - fit.path.theta().front();
  EXPECT_NEAR(turn, 0.5 * std::numbers::pi, 1e-3);
}

TEST(SplineFit, ClosedLoopIsContinuousAcrossTheSeam) {
  auto pts = circle(30.0, 2 * std::numbers::pi * 30.0, 0.5, 0.3);
  pts.pop_back();  // the loop closes itself
  const auto fit = fit_reference_path(pts, {.tolerance = 1e-7, .closed = true});
  EXPECT_NEAR(fit.path.length(), 2 * std::numbers::pi * 30.0, 1e-4);
  const auto& p = fit.path;
  // The seam closes to a few times the tolerance (the lap is fitted open, with the other end's points as margin).
  EXPECT_NEAR(p.x().front(), p.x().back(), 1e-6);
  EXPECT_NEAR(p.y().front(), p.y().back(), 1e-6);
  EXPECT_NEAR(p.theta().back() - p.theta().front(), 2 * std::numbers::pi, 1e-6);
  for (double k : p.kappa()) EXPECT_NEAR(k, 1.0 / 30.0, 3e-6);
}

TEST(SplineFit, RouteCentreLineFitsTheReferenceRoad) {
  // Default tolerance (1 cm): curvature within 2 % of its amplitude inside, 12 % at the very ends (measured
  // 2.0e-4 and 1.1e-3 against an amplitude of 0.01).
  const auto fit = fit_reference_path(ff::planner::reference_road_polyline(), {});
  EXPECT_TRUE(fit.within_tolerance);
  EXPECT_LE(fit.max_deviation, 0.01);
  EXPECT_NEAR(fit.path.length(), 300.0, 0.01);
  for (std::size_t i = 0; i < fit.path.knots(); ++i) {
    const double s = fit.path.spacing() * static_cast<double>(i);
    const bool inside = s > 10.0 && s < 290.0;
    EXPECT_NEAR(fit.path.kappa()[i], 0.01 * std::sin(2 * std::numbers::pi * s / 200.0), inside ? 3e-4 : 1.5e-3) << s;
  }
}

TEST(SplineFit, DegenerateInputIsRejected) {
  auto message = [](std::vector<Point2> pts, ff::planner::SplineFitOptions o = {}) {
    try {
      fit_reference_path(pts, o);
    } catch (const ff::InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({}).find("at least 2 distinct points"), std::string::npos);
  EXPECT_NE(message({{1, 1}, {1, 1}}).find("at least 2 distinct points"), std::string::npos);
  EXPECT_NE(message({{0, 0}, {1, std::nan("")}}).find("point 1 is not finite"), std::string::npos);
  EXPECT_NE(message({{0, 0}, {1, 0}}, {.tolerance = 0.0}).find("tolerance"), std::string::npos);
  EXPECT_NE(message({{0, 0}, {1, 0}}, {.closed = true}).find("at least 3"), std::string::npos);
  // Bounded sizes (issue 18: knot_spacing 1e-9 was bad_alloc, spacing 1e-4 on 200 m 823 MB, a shift by 1e12 5.4 GB).
  EXPECT_NE(message({{0, 0}, {100, 0}, {200, 5}}, {.knot_spacing = 1e-9}).find("needs more than 1,000,000 knots"),
            std::string::npos);
  EXPECT_NE(message({{0, 0}, {100, 0}, {200, 5}}, {.spacing = 1e-4}).find("needs more than 1,000,000 knots"),
            std::string::npos);
  // Far-off coordinates: a fit (or a clear error), never unbounded memory.
  const std::string shifted = message({{1e12, 1e12}, {1e12 + 100, 1e12}, {1e12 + 200, 1e12 + 5}});
  EXPECT_TRUE(shifted == "no error" || shifted.find("knots") != std::string::npos || shifted.find("tolerance") != std::string::npos)
      << shifted;
}

}  // namespace
