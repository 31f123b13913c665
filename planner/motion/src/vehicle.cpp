#include "fastfrenet/motion/vehicle.hpp"

#include <algorithm>
#include <cmath>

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

SingleTrackState single_track_step(const SingleTrackState& s, double steering_target, double acceleration, double dt,
                                   const VehicleParameters& v) {
  for (double q : {s.x, s.y, s.heading, s.velocity, s.steering, steering_target, acceleration, dt})
    require_finite(q, "single-track step input");
  if (!(dt > 0.0)) throw InvalidInput("single-track step: dt must be > 0");
  const double L = v.wheelbase();
  const double rate = std::clamp((std::clamp(steering_target, -v.delta_max, v.delta_max) - s.steering) / dt,
                                 -v.steering_rate_max, v.steering_rate_max);
  const double a_up = s.velocity > v.v_switch ? v.a_max * v.v_switch / s.velocity : v.a_max;
  double a = std::clamp(acceleration, -v.a_max, a_up);
  if (s.velocity <= 0.0 && a < 0.0) a = 0.0;
  // Substeps: the speed is kept at or above 0 by ending the braking inside the substep where it reaches 0.
  struct D { double x, y, h, v, d; };
  auto f = [&](const D& q, double acc) {
    return D{q.v * std::cos(q.h), q.v * std::sin(q.h), q.v * std::tan(q.d) / L, acc, rate};
  };
  D q{s.x, s.y, s.heading, s.velocity, s.steering};
  const int n = 4;
  const double h = dt / n;
  for (int i = 0; i < n; ++i) {
    double acc = a;
    if (acc < 0.0 && q.v + acc * h < 0.0) acc = -q.v / h;  // reach 0 exactly at the end of this substep
    const D k1 = f(q, acc);
    const D k2 = f({q.x + 0.5 * h * k1.x, q.y + 0.5 * h * k1.y, q.h + 0.5 * h * k1.h, q.v + 0.5 * h * k1.v, q.d + 0.5 * h * k1.d}, acc);
    const D k3 = f({q.x + 0.5 * h * k2.x, q.y + 0.5 * h * k2.y, q.h + 0.5 * h * k2.h, q.v + 0.5 * h * k2.v, q.d + 0.5 * h * k2.d}, acc);
    const D k4 = f({q.x + h * k3.x, q.y + h * k3.y, q.h + h * k3.h, q.v + h * k3.v, q.d + h * k3.d}, acc);
    q.x += h / 6.0 * (k1.x + 2.0 * k2.x + 2.0 * k3.x + k4.x);
    q.y += h / 6.0 * (k1.y + 2.0 * k2.y + 2.0 * k3.y + k4.y);
    q.h += h / 6.0 * (k1.h + 2.0 * k2.h + 2.0 * k3.h + k4.h);
    q.v = std::max(0.0, q.v + h * acc);
    q.d = std::clamp(q.d + h * rate, -v.delta_max, v.delta_max);
    if (acc != a) a = 0.0;  // stopped
  }
  return {q.x, q.y, q.h, q.v, q.d};
}

}  // namespace fastfrenet::planner
