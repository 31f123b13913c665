#include "fastfrenet/motion/vehicle.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "fastfrenet/kernels/errors.hpp"

namespace fastfrenet::planner {

kernels::KinematicLimits kinematic_limits(const VehicleParameters& v, double current_curvature) {
  const double L = v.wheelbase();
  require_finite(current_curvature, "current curvature");
  if (!(L > 0.0) || !(v.delta_max > 0.0) || !(v.delta_max < 1.5707963267948966) || !(v.a_max > 0.0) ||
      !(v.v_switch > 0.0) || !(v.steering_rate_max > 0.0)) {
    throw InvalidInput("vehicle parameters: wheelbase, a_max, v_switch, steering_rate_max must be > 0 and "
                       "delta_max in (0, pi/2)");
  }
  kernels::KinematicLimits k;
  k.a_max = v.a_max;
  k.v_switch = v.v_switch;
  k.kappa_max = std::tan(v.delta_max) / L;
  const double lk = L * current_curvature;
  k.kappa_dot_max = v.steering_rate_max * (1.0 + lk * lk) / L;
  return k;
}

namespace {

/// vehiclemodels' steering_constraints and acceleration_constraints.
double constrained_rate(double steering, double rate, const VehicleParameters& v) noexcept {
  if ((steering <= -v.delta_max && rate <= 0.0) || (steering >= v.delta_max && rate >= 0.0)) return 0.0;
  return std::clamp(rate, -v.steering_rate_max, v.steering_rate_max);
}
double constrained_acceleration(double velocity, double a, const VehicleParameters& v) noexcept {
  const double up = velocity > v.v_switch ? v.a_max * v.v_switch / velocity : v.a_max;
  if ((velocity <= kSingleTrackMinVelocity && a <= 0.0) || (velocity >= v.v_max && a >= 0.0)) return 0.0;
  return std::clamp(a, -v.a_max, up);
}

}  // namespace

SingleTrackState single_track_step(const SingleTrackState& s, SingleTrackInputs u, double dt, const VehicleParameters& v) {
  for (double q : {s.x, s.y, s.heading, s.velocity, s.steering, u.steering_rate, u.acceleration, dt})
    require_finite(q, "single-track step input");
  if (!(dt > 0.0)) throw InvalidInput("single-track step: dt must be > 0");
  const double L = v.wheelbase();
  using D = std::array<double, 5>;  // x, y, steering, velocity, heading (the model's order)
  auto f = [&](const D& q) {
    return D{q[3] * std::cos(q[4]), q[3] * std::sin(q[4]), constrained_rate(q[2], u.steering_rate, v),
             constrained_acceleration(q[3], u.acceleration, v), q[3] / L * std::tan(q[2])};
  };
  auto plus = [](const D& q, double h, const D& k) {
    D r;
    for (int i = 0; i < 5; ++i) r[i] = q[i] + h * k[i];
    return r;
  };
  D q{s.x, s.y, s.steering, s.velocity, s.heading};
  constexpr int n = 8;
  const double h = dt / n;
  for (int i = 0; i < n; ++i) {
    const D k1 = f(q), k2 = f(plus(q, 0.5 * h, k1)), k3 = f(plus(q, 0.5 * h, k2)), k4 = f(plus(q, h, k3));
    for (int j = 0; j < 5; ++j) q[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
  }
  return {q[0], q[1], q[4], q[3], q[2]};
}

SingleTrackState single_track_step(const SingleTrackState& s, double steering_target, double acceleration, double dt,
                                   const VehicleParameters& v) {
  require_finite(steering_target, "single-track steering target");
  require_finite(acceleration, "single-track acceleration");
  if (!(dt > 0.0)) throw InvalidInput("single-track step: dt must be > 0");
  // The friction circle a^2 + (v psi')^2 <= a_max^2, which CommonRoad's feasibility check applies at each step's
  // start: its lateral part v^2 tan(delta) / L is fixed by this state and bounds the acceleration; the steering
  // target is kept inside it at the step's end speed, so that the next step has an input too.
  const double L = v.wheelbase();
  const double lateral = s.velocity * s.velocity * std::tan(s.steering) / L;
  const double circle = std::sqrt(std::max(0.0, v.a_max * v.a_max - lateral * lateral)) * (1.0 - 1e-9);
  double a = std::clamp(constrained_acceleration(s.velocity, acceleration, v), -circle, circle);
  const bool stops = s.velocity >= 0.0 && a < 0.0 && s.velocity + a * dt <= 0.0;
  if (stops) a = -std::max(0.0, s.velocity) / dt;  // reach 0 at the end of the step, do not reverse
  const double v_end = std::max(s.velocity + a * dt, 1e-3);
  const double lateral_cap = std::atan(0.98 * v.a_max * L / (v_end * v_end));
  const double target = std::clamp(steering_target, -std::min(v.delta_max, lateral_cap), std::min(v.delta_max, lateral_cap));
  const double rate = std::clamp((target - s.steering) / dt, -v.steering_rate_max, v.steering_rate_max);
  SingleTrackState n = single_track_step(s, {rate, a}, dt, v);
  if (stops) n.velocity = 0.0;
  return n;
}

double steering_for_centre_curvature(double kappa, const VehicleParameters& v) {
  require_finite(kappa, "centre-path curvature");
  const double bk = std::min(std::abs(v.b * kappa), 0.999);
  const double delta = std::atan(v.wheelbase() * std::abs(kappa) / std::sqrt(1.0 - bk * bk));
  return std::copysign(std::min(delta, v.delta_max), kappa);
}

double centre_curvature(double steering, const VehicleParameters& v) noexcept {
  const double t = std::tan(steering), L = v.wheelbase();
  return t / std::sqrt(L * L + v.b * v.b * t * t);
}

double centre_sideslip(double steering, const VehicleParameters& v) noexcept {
  return std::atan(v.b * std::tan(steering) / v.wheelbase());
}

}  // namespace fastfrenet::planner
