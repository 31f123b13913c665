// Each kinematic check fires exactly where independent, analytic truth says it must: on a straight road the
// Cartesian motion is the Frenet motion, so a(t), v(t) and kappa(t) follow directly from the polynomials.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "fastfrenet/kernels/polynomial.hpp"
#include "test_support.hpp"

namespace ff = fastfrenet;
using ff::soa::Check;
using ff::kernels::scalar::evaluate_polynomial;

namespace {

ff::planner::ReferencePath straight_road(double length = 300.0) {
  std::vector<ff::planner::Point2> pts{{0.0, 0.0}, {length, 0.0}};
  return ff::planner::ReferencePath::from_polyline(pts, 0.5);
}

struct Evaluated {
  ff::soa::TrajectoryBatch batch;
  std::int16_t first(Check c) const { return batch.first_violation[static_cast<std::size_t>(c)][0]; }
};

Evaluated run(const ff::planner::ReferencePath& path, const ff::kernels::FrenetState& x0, const ff::planner::EndState& e,
        const ff::kernels::EvaluationSettings& st, ff::kernels::Backend backend = ff::test::kReference) {
  Evaluated r;
  ff::planner::SamplingSettings ss;
  ss.dt = st.grid.dt;
  ss.horizon = st.grid.horizon();
  ff::planner::fill_batch(std::span(&e, 1), x0, ss, r.batch);
  ff::kernels::evaluate(r.batch, path.view(), st, backend);
  return r;
}

/// First grid index in [0, last] where bad(t) holds, or kNoViolation.
std::int16_t first_index(const ff::kernels::TimeGrid& g, std::size_t last, const std::function<bool(double, int)>& bad) {
  for (std::size_t i = 0; i <= last; ++i)
    if (bad(static_cast<double>(i) * g.dt, static_cast<int>(i))) return static_cast<std::int16_t>(i);
  return ff::soa::kNoViolation;
}

ff::kernels::EvaluationSettings loose_limits() {
  ff::kernels::EvaluationSettings st;
  st.limits.a_max = 100.0;
  st.limits.v_switch = 1000.0;
  st.limits.kappa_max = 10.0;
  st.limits.kappa_dot_max = 100.0;
  return st;
}

TEST(Feasibility, AccelerationFiresAtTheFirstPointAboveAMax) {
  const auto path = straight_road();
  ff::kernels::FrenetState x0;
  x0.s = 10.0, x0.s_dot = 10.0;
  ff::planner::EndState e;
  e.t1 = 2.0, e.v1 = 20.0;  // a(t) = 15 t - 7.5 t^2, peak 7.5 at t = 1
  auto st = loose_limits();
  st.limits.a_max = 7.0;
  const auto c = ff::kernels::scalar::quartic_coefficients(10.0, 10.0, 0.0, 20.0, 0.0, 2.0);
  const auto expected = first_index(st.grid, 20, [&](double t, int) { return evaluate_polynomial(c, t).ddp > 7.0; });
  ASSERT_EQ(expected, 8);
  for (const auto& b : ff::test::supported_backends()) {
    const Evaluated r = run(path, x0, e, st, b);
    EXPECT_EQ(r.first(Check::acceleration), expected);
    EXPECT_EQ(r.first(Check::curvature), ff::soa::kNoViolation);
    EXPECT_EQ(r.batch.feasible[0], 0);
  }
  st.limits.a_max = 7.6;
  EXPECT_EQ(run(path, x0, e, st).batch.feasible[0], 1);
}

TEST(Feasibility, AccelerationAboveVSwitchUsesThePermissibleLimit) {
  const auto path = straight_road();
  ff::kernels::FrenetState x0;
  x0.s = 10.0, x0.s_dot = 10.0;
  ff::planner::EndState e;
  e.t1 = 2.0, e.v1 = 20.0;
  auto st = loose_limits();
  st.limits.a_max = 8.0;
  st.limits.v_switch = 10.0;  // a_permissible = 8 * 10 / v for v > 10
  const auto c = ff::kernels::scalar::quartic_coefficients(10.0, 10.0, 0.0, 20.0, 0.0, 2.0);
  const auto expected = first_index(st.grid, 20, [&](double t, int) {
    const auto p = evaluate_polynomial(c, t);
    const double a_perm = p.dp > 10.0 ? 8.0 * 10.0 / p.dp : 8.0;
    return p.ddp > a_perm || p.ddp < -8.0;
  });
  ASSERT_EQ(expected, 7);
  EXPECT_EQ(run(path, x0, e, st).first(Check::acceleration), expected);
}

TEST(Feasibility, BrakingBelowMinusAMaxFires) {
  const auto path = straight_road();
  ff::kernels::FrenetState x0;
  x0.s = 10.0, x0.s_dot = 12.0;
  ff::planner::EndState e;
  e.t1 = 1.5, e.v1 = 0.5;
  auto st = loose_limits();
  st.limits.a_max = 9.0;
  const auto c = ff::kernels::scalar::quartic_coefficients(10.0, 12.0, 0.0, 0.5, 0.0, 1.5);
  const auto expected = first_index(st.grid, 15, [&](double t, int) { return evaluate_polynomial(c, t).ddp < -9.0; });
  ASSERT_NE(expected, ff::soa::kNoViolation);
  EXPECT_EQ(run(path, x0, e, st).first(Check::acceleration), expected);
}

TEST(Feasibility, CurvatureCurvatureRateAndYawRateFireAtTheAnalyticPoint) {
  const auto path = straight_road();
  ff::kernels::FrenetState x0;
  x0.s = 10.0, x0.s_dot = 10.0;
  ff::planner::EndState e;
  e.t1 = 2.0, e.v1 = 10.0, e.d1 = 3.0;  // constant speed, lane change: s_dot = 10, s_ddot = 0
  const auto dc = ff::kernels::scalar::quintic_coefficients(0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 2.0);
  auto kappa = [&](double t) {  // kappa = d_ss / (1 + d_s^2)^(3/2) on a straight road
    const auto p = evaluate_polynomial(dc, t);
    const double ds = p.dp / 10.0, dss = p.ddp / 100.0;
    return dss / std::pow(1.0 + ds * ds, 1.5);
  };
  double kmax = 0.0, kdmax = 0.0;
  for (int i = 0; i <= 20; ++i) {
    kmax = std::max(kmax, std::abs(kappa(0.1 * i)));
    if (i > 0) kdmax = std::max(kdmax, std::abs(kappa(0.1 * i) - kappa(0.1 * (i - 1))) / 0.1);
  }
  auto st = loose_limits();
  st.limits.kappa_max = 0.8 * kmax;
  st.limits.kappa_dot_max = 0.8 * kdmax;
  const auto ek = first_index(st.grid, 20, [&](double t, int) { return std::abs(kappa(t)) > 0.8 * kmax; });
  const auto ekd = first_index(st.grid, 20, [&](double t, int i) {
    return i > 0 && std::abs(kappa(t) - kappa(t - 0.1)) / 0.1 > 0.8 * kdmax;
  });
  ASSERT_NE(ek, ff::soa::kNoViolation);
  ASSERT_NE(ekd, ff::soa::kNoViolation);
  for (const auto& b : ff::test::supported_backends()) {
    SCOPED_TRACE(std::string(ff::kernels::isa_name(b.isa)) + " " + std::string(ff::kernels::precision_name(b.precision)));
    const Evaluated r = run(path, x0, e, st, b);
    EXPECT_EQ(r.first(Check::curvature), ek);
    EXPECT_EQ(r.first(Check::curvature_rate), ekd);
    EXPECT_EQ(r.first(Check::yaw_rate), ek);  // |v kappa| <= kappa_max v is the curvature limit for v > 0
    EXPECT_EQ(r.first(Check::acceleration), ff::soa::kNoViolation);
    EXPECT_EQ(r.first(Check::frenet_validity), ff::soa::kNoViolation);
  }
}

TEST(Feasibility, ChecksCoverOnlyUpToT1UnlessTheWholeHorizonIsAsked) {
  // d = 0 at 10 m/s on kappa_r(s) = 0.002 s: the curvature grows along the road and passes kappa_max after t1.
  const auto path = ff::test::varying_curvature_path(0.0, 0.002, 200.0, 0.5);
  ff::kernels::FrenetState x0;
  x0.s = 20.0, x0.s_dot = 10.0;
  ff::planner::EndState e;
  e.t1 = 1.1, e.v1 = 10.0;
  auto st = loose_limits();
  st.limits.kappa_max = 0.002 * (20.0 + 10.0 * 2.05);  // crossed between t = 2.0 and 2.1
  EXPECT_EQ(run(path, x0, e, st).batch.feasible[0], 1);
  st.check_whole_horizon = true;
  EXPECT_EQ(run(path, x0, e, st).first(Check::curvature), 21);
}

TEST(Feasibility, FrenetValidityFiresBeyondTheCentreOfCurvatureAndOffThePath) {
  const auto circle = ff::test::circle_path(10.0, 60.0, 0.5);
  ff::kernels::FrenetState x0;
  x0.s = 5.0, x0.s_dot = 5.0;
  ff::planner::EndState e;
  e.t1 = 2.0, e.v1 = 5.0, e.d1 = 9.9995;  // 1 - d / R = 5e-5 < kMinOneKrD at t1
  auto st = loose_limits();
  const Evaluated r = run(circle, x0, e, st);
  EXPECT_EQ(r.first(Check::frenet_validity), 20);
  EXPECT_EQ(r.batch.feasible[0], 0);

  const auto road = straight_road(30.0);  // s(t) = 20 + 5 t leaves the 30 m path after t = 2 s
  x0.s = 20.0;
  e.d1 = 0.0;
  EXPECT_EQ(run(road, x0, e, st).first(Check::frenet_validity), 21);
}

}  // namespace
