#pragma once
/// \file
/// Kinematic feasibility checks, point by point (lane-generic). Each check keeps the first violating point index
/// as a running minimum (n = the number of points means "none"), so nothing per point is stored.

#include <cstddef>

#include "fastfrenet/kernels/lanes.hpp"
#include "fastfrenet/kernels/types.hpp"

namespace fastfrenet::kernels::FASTFRENET_TARGET {

template <class L>
struct KinematicChecker {
  using T = lane_value_t<L>;
  L neg_a_max, v_switch, a_max_v_switch, kappa_max, dkappa_step_max, none;
  L acceleration, curvature, curvature_rate, yaw_rate;  ///< first violating point index, or n

  FASTFRENET_HD KinematicChecker(const KinematicLimits& lim, double dt, std::size_t n)
      : neg_a_max(broadcast<L>(static_cast<T>(-lim.a_max))),
        v_switch(broadcast<L>(static_cast<T>(lim.v_switch))),
        a_max_v_switch(broadcast<L>(static_cast<T>(lim.a_max * lim.v_switch))),
        kappa_max(broadcast<L>(static_cast<T>(lim.kappa_max))),
        dkappa_step_max(broadcast<L>(static_cast<T>(lim.kappa_dot_max * dt))),
        none(broadcast<L>(static_cast<T>(n))),
        acceleration(none), curvature(none), curvature_rate(none), yaw_rate(none) {}

  /// Checks the point with index idx (a lane vector of the point index) and curvature kappa, speed v,
  /// acceleration a; prev_kappa is the curvature at the previous point (has_prev = false at point 0).
  ///  - acceleration: -a_max <= a <= a_permissible(v) (a_max v_switch / v above v_switch, else a_max), written
  ///    without division as a max(v, v_switch) <= a_max v_switch;
  ///  - curvature: |kappa| <= kappa_max;
  ///  - curvature rate: |kappa_i - kappa_{i-1}| / dt <= kappa_dot_max (backward difference, from point 1);
  ///  - yaw rate: |v kappa| <= kappa_max v. The yaw rate of a path point is exactly v kappa, so for v > 0 this is
  ///    the curvature limit, at v = 0 it holds, and for v < 0 (driving backwards) it never holds; evaluated in that
  ///    form, which needs no multiplication.
  FASTFRENET_HD void update(L idx, bool has_prev, L kappa, L prev_kappa, L v, L a) {
    const L zero = broadcast<L>(T(0));
    const auto acc_bad = (a < neg_a_max) | (a * max(v, v_switch) > a_max_v_switch);
    acceleration = min_where(acc_bad, acceleration, idx);
    const auto kappa_bad = abs(kappa) > kappa_max;
    curvature = min_where(kappa_bad, curvature, idx);
    yaw_rate = min_where((v < zero) | (kappa_bad & (v > zero)), yaw_rate, idx);
    if (has_prev) curvature_rate = min_where(abs(kappa - prev_kappa) > dkappa_step_max, curvature_rate, idx);
  }
};

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET
