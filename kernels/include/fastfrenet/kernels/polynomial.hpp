#pragma once
/// \file
/// Closed-form boundary-value polynomials of the Frenet sampler (no linear solve) and their evaluation.

#include <array>

#include "fastfrenet/kernels/lanes.hpp"

namespace fastfrenet::kernels::FASTFRENET_TARGET {

/// Coefficients c_0..c_5 of p(u) = sum c_k u^k.
template <class L>
using Coefficients = std::array<L, 6>;

/// Quintic with p(0) = x0, p'(0) = v0, p''(0) = a0, p(U) = x1, p'(U) = v1, p''(U) = a1 (lateral motion, s-sampling).
/// Requires U > 0.
template <class L>
FASTFRENET_HD inline Coefficients<L> quintic_coefficients(L x0, L v0, L a0, L x1, L v1, L a1, L U) {
  using T = lane_value_t<L>;
  const L U2 = U * U, U3 = U2 * U;
  const L dx = x1 - x0;
  const L inv2U3 = broadcast<L>(T(0.5)) / U3;
  const L c3 = (T(20) * dx - (T(8) * v1 + T(12) * v0) * U - (T(3) * a0 - a1) * U2) * inv2U3;
  const L c4 = (T(-30) * dx + (T(14) * v1 + T(16) * v0) * U + (T(3) * a0 - T(2) * a1) * U2) * inv2U3 / U;
  const L c5 = (T(12) * dx - T(6) * (v1 + v0) * U - (a0 - a1) * U2) * inv2U3 / U2;
  return {x0, v0, T(0.5) * a0, c3, c4, c5};
}

/// Quartic with p(0) = x0, p'(0) = v0, p''(0) = a0, p'(U) = v1, p''(U) = a1 (velocity keeping); c_5 = 0.
template <class L>
FASTFRENET_HD inline Coefficients<L> quartic_coefficients(L x0, L v0, L a0, L v1, L a1, L U) {
  using T = lane_value_t<L>;
  const L dv = v1 - v0;
  const L c3 = (T(3) * dv - (T(2) * a0 + a1) * U) / (T(3) * U * U);
  const L c4 = ((a0 + a1) * U - T(2) * dv) / (T(4) * U * U * U);
  return {x0, v0, T(0.5) * a0, c3, c4, broadcast<L>(T(0))};
}

/// p(u), p'(u), p''(u) by Horner's scheme.
template <class L>
struct PolyValue {
  L p, dp, ddp;
};

template <class L>
FASTFRENET_HD inline PolyValue<L> evaluate_polynomial(const Coefficients<L>& c, L u) {
  using T = lane_value_t<L>;
  const L p = fmadd(fmadd(fmadd(fmadd(fmadd(c[5], u, c[4]), u, c[3]), u, c[2]), u, c[1]), u, c[0]);
  const L dp = fmadd(fmadd(fmadd(fmadd(T(5) * c[5], u, T(4) * c[4]), u, T(3) * c[3]), u, T(2) * c[2]), u, c[1]);
  const L ddp = fmadd(fmadd(fmadd(T(20) * c[5], u, T(12) * c[4]), u, T(6) * c[3]), u, T(2) * c[2]);
  return {p, dp, ddp};
}

/// Third derivative p'''(u).
template <class L>
FASTFRENET_HD inline L polynomial_third_derivative(const Coefficients<L>& c, L u) {
  using T = lane_value_t<L>;
  return fmadd(fmadd(T(60) * c[5], u, T(24) * c[4]), u, T(6) * c[3]);
}

/// Closed form of int_0^U (p'''(u))^2 du: p''' = A + B u + C u^2 with A = 6 c3, B = 24 c4, C = 60 c5.
template <class L>
FASTFRENET_HD inline L squared_jerk_integral(const Coefficients<L>& c, L U) {
  using T = lane_value_t<L>;
  const L A = T(6) * c[3], B = T(24) * c[4], C = T(60) * c[5];
  // A^2 U + A B U^2 + (B^2 + 2 A C) U^3 / 3 + B C U^4 / 2 + C^2 U^5 / 5, by Horner in U.
  const L k5 = C * C * T(0.2);
  const L k4 = B * C * T(0.5);
  const L k3 = (B * B + T(2) * A * C) * T(1.0 / 3.0);
  const L k2 = A * B;
  const L k1 = A * A;
  return fmadd(fmadd(fmadd(fmadd(k5, U, k4), U, k3), U, k2), U, k1) * U;
}

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET
