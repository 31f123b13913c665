#pragma once
/// \file
/// Smoothing-spline fit of a 2-D polyline (a route's centre line) into a ReferencePath whose heading, curvature
/// and curvature derivative come analytically from the spline.

#include <span>

#include "fastfrenet/frame/reference_path.hpp"

namespace fastfrenet::planner {

struct SplineFitOptions {
  double spacing = 0.5;        ///< knot spacing of the resulting ReferencePath (m, uniform in arc length)
  double tolerance = 0.01;     ///< largest allowed distance of the fitted curve from the input polyline (m): its
                               ///< vertices and points at most knot_spacing apart along its segments
  double knot_spacing = 1.0;   ///< spline knot spacing along the chord-length parameter (m); refined if needed
  bool closed = false;         ///< the polyline is a loop (race track): the first point follows the last
};

struct SplineFit {
  ReferencePath path;
  double max_deviation = 0.0;  ///< achieved largest distance from an input point (m)
  double penalty = 0.0;        ///< smoothing weight chosen (0 = least squares)
  bool within_tolerance = false;
};

/// Fits x(u), y(u) (u: chord length) with a uniform quintic B-spline (C4: curvature and its derivative are
/// continuous) that minimises the squared distance to the points plus `penalty` times the squared third differences
/// of the coefficients. The penalty is the largest (smoothest) one whose fit stays within `tolerance` of every
/// point (bisection over its logarithm; the knot spacing is halved, down to twice the point spacing, when even the
/// least-squares fit is not close enough), as Dierckx's smoothing factor does with a sum of squares.
/// The curve is then resampled at uniform arc length (Gauss-Legendre quadrature, Newton inversion) and heading
/// (unwrapped), curvature and curvature derivative are evaluated from its derivatives, not by differences.
/// Consecutive duplicate points are dropped. Throws InvalidInput for fewer than 2 distinct points, non-finite
/// coordinates, or bad options. For a closed loop the path covers one lap, s in [0, lap length].
SplineFit fit_reference_path(std::span<const Point2> points, const SplineFitOptions& options = {});

}  // namespace fastfrenet::planner
