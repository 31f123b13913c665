#pragma once
/// \file
/// Vehicle parameters (CommonRoad vehicle models) and the kinematic limits derived from them.

#include <cmath>

#include "fastfrenet/kernels/types.hpp"

namespace fastfrenet::planner {

struct VehicleParameters {
  double length = 4.508;             ///< m
  double width = 1.610;              ///< m
  double a = 1.1561957064;           ///< centre of gravity to front axle, m
  double b = 1.4227170936;           ///< centre of gravity to rear axle, m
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

/// State of the kinematic single-track model (CommonRoad's KS): position of its reference point, the rear axle
/// (CommonRoad's KS states and solution files give the vehicle centre, b ahead of it along the heading), heading,
/// speed, steering angle.
struct SingleTrackState {
  double x = 0.0, y = 0.0, heading = 0.0, velocity = 0.0, steering = 0.0;
};

/// Lowest speed of CommonRoad's vehicle type 2 (reversing), m/s: the model's lower speed limit.
inline constexpr double kSingleTrackMinVelocity = -13.9;

/// The KS model's inputs, constant over a step: steering velocity (rad/s) and longitudinal acceleration (m/s^2).
struct SingleTrackInputs {
  double steering_rate = 0.0, acceleration = 0.0;
};

/// One step of CommonRoad's kinematic single-track model as its vehicle models define it (vehicle_dynamics_ks:
/// x' = v cos psi, y' = v sin psi, delta' = r, v' = a, psi' = v tan(delta) / L at the rear axle), with their input
/// constraints applied at every evaluation of the right-hand side: the steering rate to +-steering_rate_max and to
/// 0 at the steering limit +-delta_max, the acceleration to [-a_max, a_max v_switch / v above v_switch, else a_max]
/// and to 0 at the speed limits [kSingleTrackMinVelocity, v_max]. The official feasibility check integrates the
/// same model (odeint). Classical Runge-Kutta in 8 substeps. Throws InvalidInput for non-finite inputs or dt <= 0.
SingleTrackState single_track_step(const SingleTrackState& rear_axle, SingleTrackInputs u, double dt,
                                   const VehicleParameters& v);

/// The step above under a steering-angle target and a wanted acceleration: the acceleration clamped to the model's
/// limits, to the friction circle at the step's start and, when braking, to the one that stops exactly at the end
/// of the step (the model itself would reverse); the steering rate that would reach the target within the step
/// (clamped), the target kept where the lateral acceleration v^2 tan(delta) / L stays below 0.98 a_max at the
/// step's end speed. All within the bounds CommonRoad's feasibility check accepts.
SingleTrackState single_track_step(const SingleTrackState& rear_axle, double steering_target, double acceleration,
                                   double dt, const VehicleParameters& v);

/// Where the vehicle centre is, b ahead of the rear axle along the heading, and back.
inline SingleTrackState centre_to_rear_axle(SingleTrackState s, const VehicleParameters& v) noexcept {
  s.x -= v.b * std::cos(s.heading), s.y -= v.b * std::sin(s.heading);
  return s;
}
inline SingleTrackState rear_axle_to_centre(SingleTrackState s, const VehicleParameters& v) noexcept {
  s.x += v.b * std::cos(s.heading), s.y += v.b * std::sin(s.heading);
  return s;
}

/// The steering angle whose steady circle takes the vehicle centre (b ahead of the rear axle) along a path of
/// curvature `kappa`: tan(delta) = L kappa / sqrt(1 - (b kappa)^2), clamped to +-delta_max; and the inverse, the
/// centre path's curvature at steering angle delta: tan(delta) / sqrt(L^2 + b^2 tan^2(delta)).
double steering_for_centre_curvature(double kappa, const VehicleParameters& v);
double centre_curvature(double steering, const VehicleParameters& v) noexcept;
/// The angle between the centre's velocity and the heading at steering angle delta: atan(b tan(delta) / L). The
/// centre's course is heading + this, its speed the rear axle's / cos(this).
double centre_sideslip(double steering, const VehicleParameters& v) noexcept;


}  // namespace fastfrenet::planner
