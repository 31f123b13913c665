#pragma once
/// \file
/// Vehicle parameters (CommonRoad vehicle models) and the kinematic limits derived from them.

#include "fastfrenet/kernels/types.hpp"

namespace fastfrenet::planner {

struct VehicleParameters {
  double length = 4.508;             ///< m
  double width = 1.610;              ///< m
  double a = 1.1562;                 ///< centre of gravity to front axle, m
  double b = 1.4227;                 ///< centre of gravity to rear axle, m
  double a_max = 11.5;               ///< m/s^2
  double v_switch = 7.319;           ///< m/s
  double v_max = 50.8;               ///< m/s
  double delta_max = 1.066;          ///< rad
  double steering_rate_max = 0.4;    ///< rad/s
  double wheelbase() const noexcept { return a + b; }

  /// CommonRoad vehicle type 2 (BMW 320i), the peer's default.
  static VehicleParameters bmw_320i() { return {}; }
};

/// Kinematic limits of the feasibility checks: kappa_max = tan(delta_max) / L, and, unless overridden, the
/// curvature-rate limit that follows from the steering-rate limit at the current curvature kappa0:
/// dkappa/dt = ddelta/dt / (L cos^2 delta) with delta = atan(L kappa0), i.e. steering_rate_max (1 + (L kappa0)^2) / L.
kernels::KinematicLimits kinematic_limits(const VehicleParameters& v, double current_curvature = 0.0);

}  // namespace fastfrenet::planner
