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
  L velocity_offset;  ///< int_0^T |v - v_des| dt + (v(T) - v_des)^2
  L distance;         ///< int_0^T d^2 dt
};

template <class L>
struct CostAccumulator {
  using T = lane_value_t<L>;
  L v_des;
  L acc, jerk, lat, vel, dist;
  L last_v;

  FASTFRENET_HD explicit CostAccumulator(double desired_velocity)
      : v_des(broadcast<L>(static_cast<T>(desired_velocity))),
        acc(broadcast<L>(T(0))), jerk(acc), lat(acc), vel(acc), dist(acc), last_v(acc) {}

  /// Adds point i with trapezoid weight w (dt inside, dt/2 at both ends); da = a_i - a_{i-1} (0 at i = 0).
  FASTFRENET_HD void add(T w, L d, L v, L a, L da) {
    const L wl = broadcast<L>(w);
    acc = fmadd(wl * a, a, acc);
    dist = fmadd(wl * d, d, dist);
    vel = fmadd(wl, abs(v - v_des), vel);
    jerk = fmadd(da, da, jerk);
    last_v = v;
  }
  /// Low-velocity mode: the lateral jerk from backward differences of d_ddot.
  FASTFRENET_HD void add_lateral_jerk(L d_ddot_step) { lat = fmadd(d_ddot_step, d_ddot_step, lat); }

  FASTFRENET_HD SampledCosts<L> finish(double dt) const {
    const L inv_dt = broadcast<L>(static_cast<T>(1.0 / dt));
    const L dv_end = last_v - v_des;
    return {acc, jerk * inv_dt, lat * inv_dt, fmadd(dv_end, dv_end, vel), dist};
  }
};

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET
