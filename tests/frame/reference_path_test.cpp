#include "fastfrenet/frame/reference_path.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/path_lookup.hpp"
#include "test_support.hpp"

namespace ff = fastfrenet;
using ff::kernels::scalar::sample_reference;

namespace {

std::vector<ff::planner::Point2> circle_points(double R, double arc_step, int n) {
  std::vector<ff::planner::Point2> pts;
  for (int i = 0; i <= n; ++i) {
    const double a = arc_step * i / R;
    pts.push_back({R * std::sin(a), R * (1 - std::cos(a))});
  }
  return pts;
}

TEST(ReferencePath, PolylineOfACircleHasCurvatureOneOverR) {
  const double R = 25.0;
  // Points every 0.5 m of arc: the knots are the points themselves, heading and curvature are central differences.
  const auto p = ff::planner::ReferencePath::from_polyline(circle_points(R, 0.5, 180), 0.5);
  EXPECT_EQ(p.knots(), 181u);
  // Second-order differences of chord-sampled points: ~7e-7 inside, ~5e-6 at the ends (one-sided).
  for (std::size_t i = 0; i < p.knots(); ++i) {
    const bool inside = i >= 3 && i + 3 < p.knots();
    EXPECT_NEAR(p.kappa()[i], 1.0 / R, inside ? 1e-6 : 1e-5);  // h^2 / (24 R^2) relative inside
    EXPECT_NEAR(p.dkappa()[i], 0.0, inside ? 1e-8 : 5e-5);
  }
  const auto view = p.view();
  for (double s = 0.0; s <= p.length(); s += 1.37) {
    const auto r = sample_reference(view, s, true);
    EXPECT_NEAR(std::hypot(r.x, r.y - R), R, 2e-6);  // on the circle
    EXPECT_NEAR(r.cos_theta, std::cos(r.theta), 1e-13);
    EXPECT_NEAR(r.sin_theta, std::sin(r.theta), 1e-13);
  }
}

TEST(ReferencePath, ResamplingAnIrregularPolylineStaysWithinChordError) {
  // Linear resampling puts knots on chords (sagitta 0.24^2 / 8R ~ 0.3 mm here), so curvature is only within ~1 %:
  // the smoothing spline of the curvilinear frame removes this; the minimal path documents it.
  const double R = 25.0;
  const auto p = ff::planner::ReferencePath::from_polyline(circle_points(R, 0.2356, 400), 0.5);
  EXPECT_NEAR(p.length(), 0.2356 * 400, 1e-3);
  for (std::size_t i = 2; i + 2 < p.knots(); ++i) EXPECT_NEAR(p.kappa()[i], 1.0 / R, 0.01 / R);
}

TEST(ReferencePath, LookupInterpolatesTheTablesAndIsContinuous) {
  const auto p = ff::test::varying_curvature_path(-0.02, 0.001, 100.0, 0.5);
  const auto view = p.view();
  for (std::size_t i = 0; i + 1 < p.knots(); ++i) {
    const auto r = sample_reference(view, p.spacing() * i, true);
    EXPECT_NEAR(r.x, p.x()[i], 1e-12);
    EXPECT_NEAR(r.y, p.y()[i], 1e-12);
    EXPECT_NEAR(r.theta, p.theta()[i], 1e-12);
    EXPECT_NEAR(r.kappa, p.kappa()[i], 1e-12);
    EXPECT_NEAR(r.dkappa, p.dkappa()[i], 1e-10);
    // continuity across the knot
    const auto left = sample_reference(view, p.spacing() * i - 1e-9, true);
    if (i > 0) {
      EXPECT_NEAR(left.theta, r.theta, 1e-9);
    }
  }
  EXPECT_FALSE(sample_reference(view, -0.1, false).in_range);
  EXPECT_FALSE(sample_reference(view, p.length() + 0.1, false).in_range);
  EXPECT_TRUE(sample_reference(view, p.length(), false).in_range);
}

TEST(ReferencePath, DuplicatePointsAreDroppedAndSpacingDividesTheLength) {
  std::vector<ff::planner::Point2> pts{{0, 0}, {0, 0}, {3.3, 0}, {3.3, 0}, {10.1, 0}};
  const auto p = ff::planner::ReferencePath::from_polyline(pts, 0.5);
  EXPECT_NEAR(p.length(), 10.1, 1e-12);
  EXPECT_LE(p.spacing(), 0.5);
  EXPECT_NEAR(p.spacing() * static_cast<double>(p.knots() - 1), 10.1, 1e-12);
  for (double k : p.kappa()) EXPECT_NEAR(k, 0.0, 1e-12);
}

TEST(ReferencePath, DegenerateInputIsRejectedWithAClearMessage) {
  auto message = [](std::vector<ff::planner::Point2> pts, double spacing = 0.5) {
    try {
      ff::planner::ReferencePath::from_polyline(pts, spacing);
    } catch (const ff::InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({}).find("at least 2 distinct points"), std::string::npos);
  EXPECT_NE(message({{1, 1}}).find("at least 2 distinct points"), std::string::npos);
  EXPECT_NE(message({{1, 1}, {1, 1}, {1, 1}}).find("at least 2 distinct points"), std::string::npos);
  EXPECT_NE(message({{0, 0}, {std::nan(""), 1}}).find("point 1 is not finite"), std::string::npos);
  EXPECT_NE(message({{0, 0}, {1, 0}}, 0.0).find("spacing"), std::string::npos);
  EXPECT_THROW(ff::planner::ReferencePath::from_tables(0.5, {0, 1}, {0, 0}, {0}, {0, 0}, {0, 0}), ff::InvalidInput);
  // Sizes that follow from the input are bounded before anything is allocated (issue 18: 823 MB for 200 m at 1e-4).
  EXPECT_NE(message({{0, 0}, {200, 0}}, 1e-4).find("needs more than 1,000,000 knots"), std::string::npos);
  EXPECT_NE(message({{0, 0}, {1e12, 0}}).find("needs more than 1,000,000 knots"), std::string::npos);
  EXPECT_EQ(message({{0, 0}, {200, 0}}, 1e-3), "no error");  // 200,000 knots
}

}  // namespace
