// The Cartesian states of the fused kernel against independent truth: numerical differentiation of the
// Cartesian curve x(t), y(t) it produces (heading = atan2 of the tangent, speed, tangential acceleration,
// curvature), on curved reference paths, in high- and low-velocity mode.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "fastfrenet/kernels/frenet_to_cartesian.hpp"
#include "test_support.hpp"

namespace ff = fastfrenet;
using ff::soa::PointQuantity;

namespace {

struct Case {
  const char* name;
  double v0, d0, t1, v1, d1;
};

ff::soa::PointStates states_of(const ff::planner::ReferencePath& path, const Case& c,
                               const ff::kernels::EvaluationSettings& st, ff::kernels::Backend backend) {
  ff::kernels::FrenetState x0;
  x0.s = 5.0, x0.s_dot = c.v0, x0.d = c.d0;
  ff::planner::SamplingSettings ss;
  ss.dt = st.grid.dt;
  ss.horizon = st.grid.horizon();
  ff::planner::EndState e;
  e.t1 = c.t1, e.v1 = c.v1, e.d1 = c.d1;
  ff::soa::TrajectoryBatch batch;
  ff::planner::fill_batch(std::span(&e, 1), x0, ss, batch);
  ff::soa::PointStates out;
  const std::uint32_t slot = 0;
  ff::kernels::evaluate_states(batch, std::span(&slot, 1), path.view(), st, backend, out);
  return out;
}

double wrap(double a) { return std::remainder(a, 2 * std::numbers::pi); }

class CartesianTruth : public ::testing::TestWithParam<Case> {};

TEST_P(CartesianTruth, MatchesNumericalDifferentiationOfThePositions) {
  const Case c = GetParam();
  for (int p = 0; p < 2; ++p) {
    const auto path = p == 0 ? ff::test::circle_path(40.0, 200.0, 0.5)
                             : ff::test::varying_curvature_path(-0.01, 0.0004, 200.0, 0.5);
    ff::kernels::EvaluationSettings st;
    st.grid.dt = 0.01;
    st.grid.points = 251;  // 2.5 s
    const auto ps = states_of(path, c, st, ff::test::kReference);
    const double h = st.grid.dt;
    for (std::size_t i = 3; i + 3 < ps.points(); ++i) {
      if (std::abs(static_cast<double>(i) * h - c.t1) < 3.5 * h) continue;  // third derivative jumps at t1
      auto X = [&](std::size_t k) { return ps.value(PointQuantity::x, 0, k); };
      auto Y = [&](std::size_t k) { return ps.value(PointQuantity::y, 0, k); };
      // Fourth-order central differences (the truth's own error is then ~1e-8, far below the tolerances).
      auto d1 = [&](auto F) { return (-F(i + 2) + 8 * F(i + 1) - 8 * F(i - 1) + F(i - 2)) / (12 * h); };
      auto d2 = [&](auto F) { return (-F(i + 2) + 16 * F(i + 1) - 30 * F(i) + 16 * F(i - 1) - F(i - 2)) / (12 * h * h); };
      const double xd = d1(X), yd = d1(Y), xdd = d2(X), ydd = d2(Y);
      const double speed = std::hypot(xd, yd);
      SCOPED_TRACE(::testing::Message() << c.name << " path " << p << " point " << i);
      EXPECT_NEAR(ps.value(PointQuantity::velocity, 0, i), speed, 1e-6 * std::max(1.0, speed));
      if (speed < 0.05) continue;  // heading and curvature are undefined at standstill
      EXPECT_NEAR(wrap(ps.value(PointQuantity::heading, 0, i) - std::atan2(yd, xd)), 0.0, 1e-6);
      EXPECT_NEAR(ps.value(PointQuantity::acceleration, 0, i), (xd * xdd + yd * ydd) / speed, 1e-4);
      EXPECT_NEAR(ps.value(PointQuantity::curvature, 0, i), (xd * ydd - yd * xdd) / (speed * speed * speed), 1e-5);
      // The heading's rate from the positions: d/dt atan2(y', x') = (x' y'' - y' x'') / |v|^2.
      EXPECT_NEAR(ps.value(PointQuantity::yaw_rate, 0, i), (xd * ydd - yd * xdd) / (speed * speed), 1e-4);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Trajectories, CartesianTruth,
                         ::testing::Values(Case{"lane_change_left", 10.0, 0.2, 2.0, 14.0, 2.5},
                                           Case{"lane_change_right_braking", 12.0, 0.5, 1.6, 6.0, -2.0},
                                           Case{"keep_lane_accelerating", 8.0, -0.3, 2.4, 13.0, -0.3},
                                           Case{"low_velocity_arc_length_mode", 1.2, 0.1, 2.2, 1.8, 0.6}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(FrenetToCartesian, ParallelFormEqualsGeneralFormWithZeroLateralDerivatives) {
  using namespace ff::kernels::scalar;
  for (double d : {-2.0, 0.0, 0.3, 1.7})
    for (double kr : {-0.05, 0.0, 0.02})
      for (double sdd : {0.0, -1.0, 2.0}) {
        const auto g = frenet_to_cartesian(d, 0.0, 0.0, kr, 0.003, 9.0, sdd);
        const auto p = frenet_to_cartesian_parallel(d, kr, 0.003, 9.0, sdd);
        EXPECT_NEAR(g.kappa, p.kappa, 1e-15);
        EXPECT_NEAR(g.v, p.v, 1e-13);
        EXPECT_NEAR(g.a, p.a, 1e-13);
      }
}

TEST(FrenetToCartesian, HeadingOffsetUsesOneMinusKappaD) {
  // The peer's defect 8: atan(d_s) instead of atan(d_s / (1 - kappa_r d)). On a circle of radius 20 m, 2 m inside,
  // with d_s = 0.1, the exact angle is atan(0.1 / 0.9).
  using namespace ff::kernels::scalar;
  const auto m = frenet_to_cartesian(2.0, 0.1, 0.0, 0.05, 0.0, 10.0, 0.0);
  // v = s_dot * sqrt(oneKrD^2 + d_s^2): speed along the true direction.
  EXPECT_NEAR(m.v, 10.0 * std::hypot(0.9, 0.1), 1e-12);
  EXPECT_NEAR(m.one_krd, 0.9, 1e-15);
}

}  // namespace
