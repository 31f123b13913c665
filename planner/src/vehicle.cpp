#include "fastfrenet/planner/vehicle.hpp"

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

}  // namespace fastfrenet::planner
