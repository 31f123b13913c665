#include "fastfrenet/kernels/polynomial.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace fastfrenet::kernels::scalar;

namespace {

TEST(Polynomial, QuinticMeetsAllSixBoundaryConditions) {
  for (double U : {0.3, 1.1, 2.7, 8.0}) {
    const auto c = quintic_coefficients(0.2, -0.4, 0.9, 3.1, 0.25, -0.6, U);
    const auto p0 = evaluate_polynomial(c, 0.0), p1 = evaluate_polynomial(c, U);
    EXPECT_DOUBLE_EQ(p0.p, 0.2);
    EXPECT_DOUBLE_EQ(p0.dp, -0.4);
    EXPECT_DOUBLE_EQ(p0.ddp, 0.9);
    EXPECT_NEAR(p1.p, 3.1, 1e-12);
    EXPECT_NEAR(p1.dp, 0.25, 1e-12);
    EXPECT_NEAR(p1.ddp, -0.6, 1e-11);
  }
}

TEST(Polynomial, QuarticMeetsFiveBoundaryConditions) {
  for (double U : {0.5, 1.1, 3.0}) {
    const auto c = quartic_coefficients(20.0, 10.0, -1.5, 0.001, 0.0, U);
    const auto p0 = evaluate_polynomial(c, 0.0), p1 = evaluate_polynomial(c, U);
    EXPECT_DOUBLE_EQ(p0.p, 20.0);
    EXPECT_DOUBLE_EQ(p0.dp, 10.0);
    EXPECT_DOUBLE_EQ(p0.ddp, -1.5);
    EXPECT_NEAR(p1.dp, 0.001, 1e-12);
    EXPECT_NEAR(p1.ddp, 0.0, 1e-12);
    EXPECT_EQ(c[5], 0.0);
  }
}

TEST(Polynomial, DerivativesMatchCentralDifferences) {
  const auto c = quintic_coefficients(1.0, 0.5, -2.0, -1.0, 0.1, 0.3, 2.0);
  const double h = 1e-5;
  for (double u = 0.1; u < 2.0; u += 0.17) {
    const auto m = evaluate_polynomial(c, u - h), p = evaluate_polynomial(c, u + h), z = evaluate_polynomial(c, u);
    EXPECT_NEAR(z.dp, (p.p - m.p) / (2 * h), 1e-8);
    EXPECT_NEAR(z.ddp, (p.dp - m.dp) / (2 * h), 1e-7);
    EXPECT_NEAR(polynomial_third_derivative(c, u), (p.ddp - m.ddp) / (2 * h), 1e-6);
  }
}

TEST(Polynomial, SquaredJerkIntegralEqualsSimpsonIntegration) {
  const auto c = quintic_coefficients(0.2, 0.0, 0.0, -2.8, 0.0, 0.0, 1.7);
  const int n = 2000;
  const double U = 1.7, h = U / n;
  double simpson = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double j = polynomial_third_derivative(c, i * h);
    simpson += (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2)) * j * j;
  }
  simpson *= h / 3;
  EXPECT_NEAR(squared_jerk_integral(c, U), simpson, 1e-9 * simpson);
}

}  // namespace
