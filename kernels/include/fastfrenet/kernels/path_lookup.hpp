#pragma once
/// \file
/// Reference-path lookup at an arc length: position, heading, curvature and curvature derivative (scalar, used once
/// per longitudinal profile point and broadcast to the lanes).

#include <cmath>
#include <cstdint>

#include "fastfrenet/kernels/lanes.hpp"
#include "fastfrenet/kernels/types.hpp"

namespace fastfrenet::kernels::FASTFRENET_TARGET {

struct ReferenceSample {
  double x, y, theta, kappa, dkappa, cos_theta, sin_theta;
  bool in_range;  ///< s within [s_begin, s_begin + length] (else the values continue the nearest end segment).
};

/// cos and sin of a small angle by Taylor series (|delta| <= 0.35 rad: error below 1e-14), std:: otherwise.
FASTFRENET_HD inline void small_angle_cos_sin(double delta, double& c, double& s) {
  if (std::abs(delta) > 0.35) {
    c = std::cos(delta);
    s = std::sin(delta);
    return;
  }
  const double q = delta * delta;
  c = 1.0 + q * (-1.0 / 2 + q * (1.0 / 24 + q * (-1.0 / 720 + q * (1.0 / 40320 + q * (-1.0 / 3628800)))));
  s = delta * (1.0 + q * (-1.0 / 6 + q * (1.0 / 120 + q * (-1.0 / 5040 + q * (1.0 / 362880 + q * (-1.0 / 39916800))))));
}

/// Samples the reference path at arc length s: kappa and kappa' always; `with_pose` adds theta, x, y and cos, sin
/// of theta (needed only for Cartesian poses).
FASTFRENET_HD inline ReferenceSample sample_reference(const ReferencePathView& path, double s, bool with_pose) {
  ReferenceSample r{};
  const std::size_t n = path.segments.size();
  s -= path.s_begin;
  r.in_range = s >= -1e-9 && s <= path.length + 1e-9;
  // Segment index by truncation of the clamped position (std::floor is a library call without SSE4.1);
  // NaN takes segment 0 (and stays NaN).
  const double pos = s * path.inv_spacing;
  // (Through int64 both ways: an unsigned conversion is a compare and branch more; pos < n - 1 there.)
  const std::size_t k = !(pos > 0.0) ? 0
                        : (pos >= static_cast<double>(n - 1) ? n - 1
                                                             : static_cast<std::size_t>(static_cast<std::int64_t>(pos)));
  const PathSegment& seg = path.segments.data()[k];
  const double u = s - static_cast<double>(static_cast<std::int64_t>(k)) * path.spacing;
  const double *kc = seg.kappa, *dkc = seg.dkappa;
  r.kappa = kc[0] + u * (kc[1] + u * (kc[2] + u * (kc[3] + u * kc[4])));
  r.dkappa = dkc[0] + u * (dkc[1] + u * (dkc[2] + u * dkc[3]));
  if (with_pose) {
    const double* c = seg.theta;
    const double delta = u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))));
    r.theta = c[0] + delta;
    r.x = seg.x[0] + u * (seg.x[1] + u * (seg.x[2] + u * seg.x[3]));
    r.y = seg.y[0] + u * (seg.y[1] + u * (seg.y[2] + u * seg.y[3]));
    double cd, sd;
    small_angle_cos_sin(delta, cd, sd);
    r.cos_theta = seg.cos0 * cd - seg.sin0 * sd;
    r.sin_theta = seg.sin0 * cd + seg.cos0 * sd;
  }
  return r;
}

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET
