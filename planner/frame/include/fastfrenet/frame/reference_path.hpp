#pragma once
/// \file
/// ReferencePath: a reference curve as uniform-arc-length lookup tables (x, y, heading, curvature, curvature
/// derivative) plus per-segment interpolants, viewed by the kernels through kernels::ReferencePathView.
///
/// This is the minimal path of the trajectory-kernel issue: built from exact tables or from a polyline by
/// resampling and finite differences. Smoothing-spline fitting and projection belong to the curvilinear frame.

#include <cstddef>
#include <span>
#include <vector>

#include "fastfrenet/kernels/types.hpp"

namespace fastfrenet::planner {

/// The most knots a reference path may have (1,000 km at 1 m, 500 km at the default 0.5 m; about 100 MB of tables
/// and segments). Inputs that would need more (a spacing far below a centimetre, a path of continental length) are
/// InvalidInput naming the length and the spacing, never an allocation that grows until the system stops it.
inline constexpr std::size_t kMaxPathKnots = 1'000'000;

struct Point2 {
  double x = 0.0, y = 0.0;
};

class ReferencePath {
 public:
  /// From knot tables at uniform spacing `spacing` (all of equal size n >= 2, finite; theta continuous/unwrapped).
  /// Throws InvalidInput naming the problem.
  static ReferencePath from_tables(double spacing, std::vector<double> x, std::vector<double> y,
                                   std::vector<double> theta, std::vector<double> kappa, std::vector<double> dkappa);

  /// From a polyline: consecutive duplicate points are dropped, the curve is resampled by arc length at a uniform
  /// spacing (the largest h <= `spacing` that divides the length), heading is the direction of the central
  /// difference (unwrapped), curvature and its derivative are central differences of heading and curvature.
  /// Needs at least 2 distinct points; NaN/Inf coordinates or spacing <= 0 throw InvalidInput.
  static ReferencePath from_polyline(std::span<const Point2> points, double spacing);

  kernels::ReferencePathView view() const noexcept;
  /// Length of the tabulated path; arc lengths run over [s_begin(), s_end()].
  double length() const noexcept { return spacing_ * static_cast<double>(x_.size() - 1); }
  double s_begin() const noexcept { return s_begin_; }
  double s_end() const noexcept { return s_begin_ + length(); }
  /// The same path with straight extensions along the end headings: `before` metres before the first knot and
  /// `after` metres after the last (each rounded up to whole knot spacings). Arc lengths keep their origin, so the
  /// extended path starts at s_begin() - before. Curvature ramps to 0 within the first extension segment.
  ReferencePath extended(double before, double after) const;
  double spacing() const noexcept { return spacing_; }
  std::size_t knots() const noexcept { return x_.size(); }
  const std::vector<double>& x() const noexcept { return x_; }
  const std::vector<double>& y() const noexcept { return y_; }
  const std::vector<double>& theta() const noexcept { return theta_; }
  const std::vector<double>& kappa() const noexcept { return kappa_; }
  const std::vector<double>& dkappa() const noexcept { return dkappa_; }

 private:
  void build_segments();
  double spacing_ = 0.0;
  double s_begin_ = 0.0;
  std::vector<double> x_, y_, theta_, kappa_, dkappa_;
  std::vector<kernels::PathSegment> segments_;
};

}  // namespace fastfrenet::planner
