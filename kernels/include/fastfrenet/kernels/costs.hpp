#pragma once
/// \file
/// Obstacle-free cost terms accumulated point by point (lane-generic): trapezoid integrals on the time grid and
/// backward-difference jerks. The jerk terms with closed forms are polynomial.hpp's squared_jerk_integral.
/// docs/math.md lists every definition.

#include <cstddef>

#include "fastfrenet/kernels/lanes.hpp"

namespace fastfrenet::kernels::FASTFRENET_TARGET {

template <class L>
struct SampledCosts {
  L acceleration;     ///< int_0^T a^2 dt
  L jerk;             ///< int_0^T (da/dt)^2 dt, backward differences
  L lateral_jerk_fd;  ///< int_0^T (d d_ddot/dt)^2 dt, backward differences (used in low-velocity mode)
  L velocity_offset;  ///< int_0^T |v - v_des| dt + (v(T) - v_des)^2 (or the frenetix form, VelocityOffsetForm)
  L distance;         ///< int_0^T (d - d_des)^2 dt
};

/// Per-lane accumulators. Sums run with unit weights; finish() applies the trapezoid end weights (1/2 at the
/// first and last point) and dt, which saves a multiplication per term and point.
template <class L>
struct CostAccumulator {
  using T = lane_value_t<L>;
  L v_des, d_des;
  L acc, jerk, lat, vel, dist;
  L vel_tail;  ///< sum of (v - v_des)^2 over the tail points (VelocityOffsetForm::frenetix_tail_norm)

  FASTFRENET_HD CostAccumulator(double desired_velocity, double desired_offset)
      : v_des(broadcast<L>(static_cast<T>(desired_velocity))), d_des(broadcast<L>(static_cast<T>(desired_offset))),
        acc(broadcast<L>(T(0))), jerk(acc), lat(acc), vel(acc), dist(acc), vel_tail(acc) {}

  /// Adds one point; da = a_i - a_{i-1} (0 at the first point).
  FASTFRENET_HD void add(L d, L v, L a, L da) {
    acc = fmadd(a, a, acc);
    const L e = d - d_des;  // exact for d_des = 0: the plain d^2 integral
    dist = fmadd(e, e, dist);
    vel += abs(v - v_des);
    jerk = fmadd(da, da, jerk);
  }
  /// A point of the frenetix form's tail (the last floor(points / 2) points).
  FASTFRENET_HD void add_tail_velocity(L v) {
    const L e = v - v_des;
    vel_tail = fmadd(e, e, vel_tail);
  }
  /// Low-velocity mode: the lateral jerk from backward differences of d_ddot.
  FASTFRENET_HD void add_lateral_jerk(L d_ddot_step) { lat = fmadd(d_ddot_step, d_ddot_step, lat); }

  /// (first_*, last_*): d, v, a at the first and the last point.
  /// tail_norm: the velocity offset in VelocityOffsetForm::frenetix_tail_norm.
  FASTFRENET_HD SampledCosts<L> finish(double dt, L first_d, L first_v, L first_a, L last_d, L last_v,
                                       L last_a, bool tail_norm = false) const {
    const L h = broadcast<L>(T(0.5));
    const L dtl = broadcast<L>(static_cast<T>(dt));
    const L inv_dt = broadcast<L>(static_cast<T>(1.0 / dt));
    const L a_int = (acc - h * fmadd(first_a, first_a, last_a * last_a)) * dtl;
    const L e0 = first_d - d_des, e1 = last_d - d_des;
    const L d_int = (dist - h * fmadd(e0, e0, e1 * e1)) * dtl;
    const L v_int = (vel - h * (abs(first_v - v_des) + abs(last_v - v_des))) * dtl;
    const L dv_end = last_v - v_des;
    const L v_spread = tail_norm ? sqrt_lanes(vel_tail) : v_int;
    return {a_int, jerk * inv_dt, lat * inv_dt, fmadd(dv_end, dv_end, v_spread), d_int};
  }
};

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET
