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
/// With oneKrD = 1 - kappa_r d and dtheta the angle between trajectory and reference, tan(dtheta) = d_s / oneKrD
/// and cos(dtheta) = oneKrD / sqrt(oneKrD^2 + d_s^2): one reciprocal square root and one division replace the
/// atan/cos/tan of the textbook form (docs/math.md has the derivation).
template <class L>
FASTFRENET_HD inline CartesianMotion<L> frenet_to_cartesian(L d, L d_s, L d_ss, L kappa_r, L dkappa_r, L s_dot,
                                                          L s_ddot) {
  using T = lane_value_t<L>;
  const L one_krd = fmadd(-kappa_r, d, broadcast<L>(T(1)));
  const L q = fmadd(one_krd, one_krd, d_s * d_s);
  const L r = rsqrt_full(q);                      // 1 / sqrt(q)
  const L sq = q * r;                         // sqrt(q) = oneKrD / cos(dtheta)
  const L inv_one_krd = broadcast<L>(T(1)) / one_krd;
  const L tan_dt = d_s * inv_one_krd;         // tan(dtheta)
  const L cos_dt = one_krd * r;               // cos(dtheta)
  const L inv_cos = sq * inv_one_krd;         // 1 / cos(dtheta)
  const L kd = fmadd(dkappa_r, d, kappa_r * d_s);  // kappa_r' d + kappa_r d_s = d/ds (kappa_r d)
  const L kappa = fmadd(fmadd(kd, tan_dt, d_ss) * (cos_dt * cos_dt) , inv_one_krd, kappa_r) * cos_dt * inv_one_krd;
  const L v = s_dot * sq;
  const L a = fmadd(s_ddot, sq, s_dot * s_dot * inv_cos * fmadd(d_s, fmadd(kappa, sq, -kappa_r), -kd));
  return {kappa, v, a, one_krd};
}

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET
