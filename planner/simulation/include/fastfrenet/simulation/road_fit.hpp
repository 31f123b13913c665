#pragma once
/// \file
/// A reference path moved sideways where the ego's box would leave the road if its centre followed the lane's
/// centre line: in tight turns a kinematic single-track body turns less than its centre's course (by the sideslip
/// asin(b kappa), 14 degrees at a 6 m radius), so its front swings over the outer edge while the inner corner of a
/// junction cuts the other side. The sampled trajectories end at offsets from the reference, so a reference the
/// box cannot follow leaves every fast candidate off the road in such a turn: the planner then creeps towards it
/// and stands (docs/evaluation.md, session 14).

#include <cstddef>

#include "fastfrenet/frame/reference_path.hpp"
#include "fastfrenet/frame/spline_fit.hpp"
#include "fastfrenet/funnel/road_boundary.hpp"

namespace fastfrenet::planner {

/// The ego's box as the road check places it: centred on the planned point, half sizes in m, and the planned
/// point's distance ahead of the rear axle of a kinematic single-track vehicle (0: the box follows the course).
struct RoadFitBox {
  double half_length = 0.0, half_width = 0.0;
  double rear_axle_offset = 0.0;
};

struct RoadFitOptions {
  /// m the box should keep from the road's edge on both sides (tested as the box moved by +-clearance sideways);
  /// where the road is narrower, the reference moves only to where the box itself fits.
  double clearance = 0.15;
  double max_shift = 1.0;  ///< m the reference may move sideways at any point
  double step = 0.05;      ///< m, resolution of the sideways search
  /// m, standard deviation of the Gaussian that smooths the shifts along the path: a sideways move of A over a
  /// length of about sigma adds a curvature rate of about A / sigma^3 per metre, which the feasibility checks
  /// bound (0.155 1/(m s) for the BMW 320i), so the moves are kept long.
  double smoothing = 3.0;
  int iterations = 4;  ///< measure, move, fit: at most this many rounds (a measure that needs no move ends it)
};

struct RoadFitResult {
  ReferencePath path;
  std::size_t moved_knots = 0;   ///< knots of the input path whose box needed a move (first round)
  std::size_t rounds = 0;        ///< rounds of moves the returned path has (0: the input)
  double largest_shift = 0.0;    ///< m, at most the final path's sideways distance from the input (rounds' largest added)
  std::size_t unfit_knots = 0;   ///< knots (of the final path) where no offset within max_shift fits the box
  /// Knots where the box centred on the path (offset 0) meets the road's edge: on the input, on the result.
  std::size_t off_road_before = 0, off_road_after = 0;
};

/// Moves `path` sideways where the box at offset 0 (heading: the path's course less the body's sideslip at the
/// path's curvature) does not keep `clearance` from the road edge: per knot, the nearest offset that does (or, if
/// none, the nearest that fits at all), smoothed along the path, applied, and the moved points fitted again with
/// `fit` (round after round, the next measuring the moved path); of the paths so far the one with the fewest knots
/// where the box meets the edge is returned (the latest on ties), so the result is never worse than the input by
/// that count. Knots where the box keeps its clearance are not moved, so straight roads and wide turns keep the
/// centre line. Throws InvalidInput for bad options.
RoadFitResult fit_reference_to_road(const ReferencePath& path, const RoadBoundary& road, const RoadFitBox& box,
                                    const SplineFitOptions& fit, const RoadFitOptions& options = {});

}  // namespace fastfrenet::planner
