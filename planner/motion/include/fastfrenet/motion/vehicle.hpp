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

/// State of the kinematic single-track model (CommonRoad's KS): position of the reference point, heading, speed,
/// steering angle.
struct SingleTrackState {
  double x = 0.0, y = 0.0, heading = 0.0, velocity = 0.0, steering = 0.0;
};

/// One time step of the kinematic single-track model under constant controls: x' = v cos psi, y' = v sin psi,
/// psi' = v tan(delta) / L, v' = a, delta' = r, with the steering rate r that would reach `steering_target` within
/// the step, clamped to +-steering_rate_max, the steering angle to +-delta_max, and the acceleration to CommonRoad's
/// limit (+-a_max, above v_switch a_max v_switch / v for accelerating); the speed stops at 0 instead of reversing.
/// Integrated by classical Runge-Kutta in 4 substeps. Throws InvalidInput for non-finite inputs or dt <= 0.
SingleTrackState single_track_step(const SingleTrackState& s, double steering_target, double acceleration, double dt,
                                   const VehicleParameters& v);

}  // namespace fastfrenet::planner
