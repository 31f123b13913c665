#pragma once
/// \file
/// The exact Werling transform of one Frenet point to Cartesian curvature, speed and acceleration (lane-generic).

#include "fastfrenet/kernels/lanes.hpp"

namespace fastfrenet::kernels::FASTFRENET_TARGET {

template <class L>
struct CartesianMotion {
  L kappa;    ///< curvature of the Cartesian path
  L v;        ///< speed
  L a;        ///< tangential acceleration
  L one_krd;  ///< 1 - kappa_r d (must stay > 0)
};

/// Frenet (d, d_s = dd/ds, d_ss = d^2 d/ds^2, s_dot, s_ddot) on a reference with curvature kappa_r and curvature
/// derivative dkappa_r at s -> Cartesian (kappa, v, a).
///
/// With oneKrD = 1 - kappa_r d, dtheta the angle between trajectory and reference, q = oneKrD^2 + d_s^2 and
/// r = 1/sqrt(q): tan(dtheta) = d_s / oneKrD, cos(dtheta) = oneKrD r, so the textbook
///   kappa = ((d_ss + kd tan) cos^2 / oneKrD + kappa_r) cos / oneKrD          (kd = dkappa_r d + kappa_r d_s)
/// becomes kappa = (r^2 (d_ss oneKrD + kd d_s) + kappa_r) r without any division, v = s_dot sqrt(q), and
///   a = s_ddot sqrt(q) + s_dot^2 sqrt(q) / oneKrD (d_s (kappa sqrt(q) - kappa_r) - kd).
/// One reciprocal square root and one division replace atan/cos/tan (docs/math.md has the derivation).
template <class L>
FASTFRENET_HD inline CartesianMotion<L> frenet_to_cartesian(L d, L d_s, L d_ss, L kappa_r, L dkappa_r, L s_dot,
                                                          L s_ddot) {
  using T = lane_value_t<L>;
  const L one_krd = fmadd(-kappa_r, d, broadcast<L>(T(1)));
  const L q = fmadd(one_krd, one_krd, d_s * d_s);
  const L r = rsqrt_full(q);
  const L sq = q * r;                              // sqrt(q) = oneKrD / cos(dtheta)
  const L kd = fmadd(dkappa_r, d, kappa_r * d_s);  // d/ds (kappa_r d)
  const L kappa = fmadd(r * r, fmadd(d_ss, one_krd, kd * d_s), kappa_r) * r;
  const L v = s_dot * sq;
  const L inv_cos = sq / one_krd;
  const L a = fmadd(s_ddot, sq, s_dot * s_dot * inv_cos * fmadd(d_s, fmadd(kappa, sq, -kappa_r), -kd));
  return {kappa, v, a, one_krd};
}

/// The same transform for a point moving parallel to the reference (d_s = d_ss = 0, as after t1, where d is
/// held): kappa = kappa_r / oneKrD, v = s_dot oneKrD, a = s_ddot oneKrD - s_dot^2 dkappa_r d. Tested equal to
/// frenet_to_cartesian with zero lateral derivatives.
template <class L>
FASTFRENET_HD inline CartesianMotion<L> frenet_to_cartesian_parallel(L d, L kappa_r, L dkappa_r, L s_dot, L s_ddot) {
  using T = lane_value_t<L>;
  const L one_krd = fmadd(-kappa_r, d, broadcast<L>(T(1)));
  const L kappa = kappa_r / one_krd;
  const L v = s_dot * one_krd;
  const L a = fmadd(s_ddot, one_krd, -(s_dot * s_dot) * (dkappa_r * d));
  return {kappa, v, a, one_krd};
}

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET
