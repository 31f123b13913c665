#include "fastfrenet/frame/curvilinear_frame.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/path_lookup.hpp"
#include "fastfrenet/workload/reference_workload.hpp"
#include "test_support.hpp"

namespace ff = fastfrenet;
using ff::planner::CurvilinearFrame;

namespace {

std::vector<ff::planner::ReferencePath> curved_paths() {
  std::vector<ff::planner::Point2> line{{0, 0}, {120, 40}};
  return {ff::test::circle_path(20.0, 70.0, 0.5),                           // kappa = 0.05
          ff::test::varying_curvature_path(-0.02, 0.0006, 150.0, 0.5),      // clothoid-like
          ff::planner::ReferencePath::from_polyline(line, 0.5),              // straight
          ff::planner::reference_workload().path};                           // S-curve of the benchmark
}

TEST(CurvilinearFrame, ProjectionInvertsToCartesian) {
  std::mt19937 rng(5);
  for (const auto& path : curved_paths()) {
    const CurvilinearFrame frame(path);
    std::uniform_real_distribution<double> s_dist(frame.path_begin() + 1.0, frame.path_end() - 1.0);
    std::uniform_real_distribution<double> d_dist(-6.0, 6.0);
    for (int k = 0; k < 300; ++k) {
      const double s = s_dist(rng), d = d_dist(rng);
      const auto q = frame.to_cartesian(s, d);
      const auto p = frame.project(q);
      ASSERT_TRUE(p.in_range);
      EXPECT_FALSE(p.ambiguous);
      EXPECT_NEAR(p.s, s, 1e-9);
      EXPECT_NEAR(p.d, d, 1e-9);
      const auto ph = frame.project(q, s + 2.0);  // windowed search from a nearby hint
      EXPECT_NEAR(ph.s, s, 1e-9);
      EXPECT_NEAR(ph.d, d, 1e-9);
      const auto back = frame.to_cartesian(p.s, p.d);
      EXPECT_NEAR(back.x, q.x, 1e-9);
      EXPECT_NEAR(back.y, q.y, 1e-9);
    }
  }
}

TEST(CurvilinearFrame, EndsAreExtendedByBoundedStraightLinesAndBeyondIsOutOfRange) {
  const auto path = ff::test::circle_path(30.0, 60.0, 0.5);
  const CurvilinearFrame frame(path, {.extension = 10.0});
  EXPECT_NEAR(frame.s_min(), -10.0, 1e-12);
  EXPECT_NEAR(frame.s_max(), 70.0, 1e-12);
  // Inside the start extension: a straight line along the start heading (+x), so (s, d) = (x, y).
  const auto p = frame.project({-4.0, 1.5});
  EXPECT_TRUE(p.in_range);
  EXPECT_NEAR(p.s, -4.0, 1e-9);
  EXPECT_NEAR(p.d, 1.5, 1e-9);
  // Beyond the extension: a clear out-of-range result, and to_cartesian refuses.
  EXPECT_FALSE(frame.project({-25.0, 0.0}).in_range);
  EXPECT_THROW(frame.to_cartesian(-10.5, 0.0), ff::InvalidInput);
  EXPECT_THROW(frame.to_cartesian(70.5, 0.0), ff::InvalidInput);
  EXPECT_THROW(CurvilinearFrame(path, {.extension = 1000.0}), ff::InvalidInput);
  // The kernel sees the extension too: a trajectory may run past the end of the route.
  EXPECT_TRUE(ff::kernels::scalar::sample_reference(frame.view(), 65.0, false).in_range);
}

TEST(CurvilinearFrame, PicksTheNearBranchAndReportsAmbiguity) {
  // A U-turn: two straight legs 8 m apart joined by a half circle of radius 4 m.
  std::vector<ff::planner::Point2> pts;
  for (int i = 0; i <= 100; ++i) pts.push_back({0.5 * i, 0.0});
  for (int i = 1; i < 63; ++i) {
    const double a = std::numbers::pi * i / 63.0;
    pts.push_back({50.0 + 4.0 * std::sin(a), 4.0 - 4.0 * std::cos(a)});
  }
  for (int i = 0; i <= 100; ++i) pts.push_back({50.0 - 0.5 * i, 8.0});
  const CurvilinearFrame frame(ff::planner::ReferencePath::from_polyline(pts, 0.25));
  // 3 m above the lower leg is 5 m below the upper one: the nearest branch is the lower leg.
  const auto low = frame.project({20.0, 3.0});
  EXPECT_NEAR(low.s, 20.0, 1e-6);
  EXPECT_NEAR(low.d, 3.0, 1e-6);
  EXPECT_FALSE(low.ambiguous);
  // Half way between the legs both are equally near: ambiguous.
  EXPECT_TRUE(frame.project({20.0, 4.0}).ambiguous);
  // With a hint on the upper leg the windowed search stays on it (the branch that continuity asks for).
  const double s_upper = frame.project({20.0, 7.0}).s;
  const auto up = frame.project({20.0, 3.0}, s_upper);
  EXPECT_NEAR(up.s, s_upper, 1e-6);
  EXPECT_NEAR(up.d, 5.0, 1e-6);  // the upper leg runs in -x: its left is -y
}

TEST(CurvilinearFrame, StateConversionRoundTrips) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const auto& path : curved_paths()) {
    const CurvilinearFrame frame(path);
    for (int k = 0; k < 200; ++k) {
      const double s = frame.path_begin() + 5.0 + (frame.path_end() - frame.path_begin() - 10.0) * (0.5 + 0.5 * u(rng));
      const auto ref = ff::kernels::scalar::sample_reference(frame.view(), s, true);
      ff::planner::CartesianState c;
      const auto q = frame.to_cartesian(s, 4.0 * u(rng));
      c.x = q.x, c.y = q.y;
      c.heading = ref.theta + 0.8 * u(rng);
      c.velocity = k % 10 == 0 ? 0.0 : 15.0 + 15.0 * u(rng);  // standstill included
      c.acceleration = 3.0 * u(rng);
      c.curvature = 0.1 * u(rng);
      const auto f = frame.to_frenet(c);
      const auto back = frame.to_cartesian(f);
      EXPECT_NEAR(back.x, c.x, 1e-9);
      EXPECT_NEAR(back.y, c.y, 1e-9);
      EXPECT_NEAR(std::remainder(back.heading - c.heading, 2 * std::numbers::pi), 0.0, 1e-12);
      EXPECT_NEAR(back.velocity, c.velocity, 1e-9);
      EXPECT_NEAR(back.acceleration, c.acceleration, 1e-9);
      EXPECT_NEAR(back.curvature, c.curvature, 1e-9);
      const auto again = frame.to_frenet(back, f.s);
      EXPECT_NEAR(again.s, f.s, 1e-9);
      EXPECT_NEAR(again.d, f.d, 1e-9);
      EXPECT_NEAR(again.d_s, f.d_s, 1e-9);
      EXPECT_NEAR(again.d_ss, f.d_ss, 1e-7);
      EXPECT_NEAR(again.s_dot, f.s_dot, 1e-9);
      EXPECT_NEAR(again.s_ddot, f.s_ddot, 1e-8);
      EXPECT_NEAR(again.d_dot, f.d_s * f.s_dot, 1e-12);
    }
  }
}

TEST(CurvilinearFrame, InitialStateMatchesTheKernelsFirstPoint) {
  // The planning cycle starts from to_frenet; the kernel's point 0 must be that same Cartesian state.
  const auto w = ff::planner::reference_workload();
  const CurvilinearFrame frame(w.path);
  ff::planner::CartesianState c;
  const auto q = frame.to_cartesian(25.0, 0.7);
  const auto ref = ff::kernels::scalar::sample_reference(frame.view(), 25.0, true);
  c.x = q.x, c.y = q.y, c.heading = ref.theta + 0.05, c.velocity = 11.0, c.acceleration = 0.8, c.curvature = 0.004;
  const auto x0 = frame.to_frenet(c);
  ff::planner::EndState e;
  e.t1 = 2.0, e.v1 = 12.0, e.d1 = 0.0;
  ff::soa::TrajectoryBatch batch;
  ff::planner::fill_batch(std::span(&e, 1), x0, w.sampling, batch);
  ff::soa::PointStates ps;
  const std::uint32_t slot = 0;
  ff::kernels::evaluate_states(batch, std::span(&slot, 1), frame.view(), w.evaluation, ff::test::kReference, ps);
  using Q = ff::soa::PointQuantity;
  EXPECT_NEAR(ps.value(Q::x, 0, 0), c.x, 1e-9);
  EXPECT_NEAR(ps.value(Q::y, 0, 0), c.y, 1e-9);
  EXPECT_NEAR(ps.value(Q::heading, 0, 0), c.heading, 1e-9);
  EXPECT_NEAR(ps.value(Q::velocity, 0, 0), c.velocity, 1e-9);
  EXPECT_NEAR(ps.value(Q::acceleration, 0, 0), c.acceleration, 1e-9);
  EXPECT_NEAR(ps.value(Q::curvature, 0, 0), c.curvature, 1e-9);
}

TEST(CurvilinearFrame, BatchProjectionFollowsAPrediction) {
  const CurvilinearFrame frame(ff::test::circle_path(25.0, 120.0, 0.5));
  std::vector<ff::planner::Point2> pts;
  for (int i = 0; i < 60; ++i) pts.push_back(frame.to_cartesian(5.0 + 1.7 * i, 1.0 + 0.02 * i));
  std::vector<ff::planner::Projection> out(pts.size());
  frame.project(pts, out);
  for (int i = 0; i < 60; ++i) {
    EXPECT_NEAR(out[i].s, 5.0 + 1.7 * i, 1e-9);
    EXPECT_NEAR(out[i].d, 1.0 + 0.02 * i, 1e-9);
  }
}

/// The batch (knot walk, then independent Newton solves) must give what one hinted query per point gives with the
/// previous foot point as the hint: on gentle and tight curves (the monotone proof fails and the scan decides),
/// through points beyond the frame's ends and near the centre of curvature (ambiguous), and after jumps.
TEST(CurvilinearFrame, BatchProjectionEqualsSequentialHintedQueries) {
  std::mt19937 rng(11);
  std::vector<ff::planner::ReferencePath> paths = curved_paths();
  paths.push_back(ff::test::circle_path(3.0, 15.0, 0.5));  // kappa = 1/3: |d| of a few metres is not provably unique
  for (const auto& path : paths) {
    const CurvilinearFrame frame(path);
    std::uniform_real_distribution<double> jump(0.0, 1.0), dd(-0.3, 0.3);
    std::vector<ff::planner::Point2> pts;
    double s = frame.s_min() - 3.0, d = 0.5;
    const double radius = path.kappa()[path.knots() / 2] != 0.0 ? 1.0 / std::abs(path.kappa()[path.knots() / 2]) : 1e9;
    for (int i = 0; i < 400; ++i) {
      s += jump(rng) < 0.03 ? 8.0 : 0.3;  // mostly along the path, sometimes a jump beyond the knot walk
      d = std::clamp(d + dd(rng), -std::min(6.0, 0.99 * radius), std::min(6.0, 0.99 * radius));
      const double sc = std::clamp(s, frame.s_min(), frame.s_max());
      const ff::planner::Point2 p = frame.to_cartesian(sc, d);
      // Beyond the ends the point continues straight along the end direction (out of range).
      const double beyond = s - sc;
      const auto r = ff::kernels::scalar::sample_reference(frame.view(), sc, true);
      pts.push_back({p.x + beyond * r.cos_theta, p.y + beyond * r.sin_theta});
      if (s > frame.s_max() + 5.0) s = frame.s_min() - 3.0;
    }
    std::vector<ff::planner::Projection> out(pts.size());
    frame.project(pts, out);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const auto expect = (i > 0 && out[i - 1].in_range) ? frame.project(pts[i], out[i - 1].s) : frame.project(pts[i]);
      SCOPED_TRACE(i);
      ASSERT_EQ(out[i].in_range, expect.in_range);
      EXPECT_EQ(out[i].ambiguous, expect.ambiguous);
      EXPECT_NEAR(out[i].s, expect.s, 1e-9);
      EXPECT_NEAR(out[i].d, expect.d, 1e-9);
    }
  }
}

TEST(CurvilinearFrame, BadInputIsRejected) {
  const CurvilinearFrame frame(ff::test::circle_path(10.0, 40.0, 0.5));
  EXPECT_THROW(frame.project({std::nan(""), 0.0}), ff::InvalidInput);
  EXPECT_THROW(frame.project({1.0, 0.0}, std::nan("")), ff::InvalidInput);
  std::vector<ff::planner::Point2> pts{{1.0, 0.0}, {2.0, std::numeric_limits<double>::infinity()}};
  std::vector<ff::planner::Projection> out(2);
  EXPECT_THROW(frame.project(pts, out), ff::InvalidInput);
  out.resize(1);
  EXPECT_THROW(frame.project(pts, out), ff::InvalidInput);
  ff::planner::CartesianState c;
  c.x = 5.0, c.y = 0.5, c.heading = std::numbers::pi, c.velocity = 5.0;  // driving against the path
  EXPECT_THROW(frame.to_frenet(c), ff::InvalidInput);
  c.heading = 0.3;
  c.velocity = std::nan("");
  EXPECT_THROW(frame.to_frenet(c), ff::InvalidInput);
  c.velocity = -1.0;
  EXPECT_THROW(frame.to_frenet(c), ff::InvalidInput);
  ff::kernels::FrenetState f;
  f.s = 100.0;
  EXPECT_THROW(frame.to_cartesian(f), ff::InvalidInput);
  f.s = 20.0, f.d = 10.0;  // on the centre of curvature
  EXPECT_THROW(frame.to_cartesian(f), ff::InvalidInput);
}

}  // namespace
