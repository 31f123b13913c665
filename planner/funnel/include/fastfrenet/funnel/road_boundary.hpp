#pragma once
/// \file
/// Road compliance: the drivable area is the union of the lanelets the ego may use, and its edge is the set of
/// lanelet-bound segments that do not border another such lanelet (as CommonRoad's `obb_rectangles` boundary,
/// which keeps only the contour of the union: no edges between adjacent or successive lanelets, none inside forks,
/// merges or junctions). Lanelet start and end edges are never boundary, so open lane ends (the map border) let a
/// vehicle leave. A trajectory violates the road when the ego's swept box meets an edge segment in some interval,
/// or when its first pose is off the road (a box entirely outside touches no edge).

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fastfrenet/funnel/collision.hpp"
#include "fastfrenet/scenario/scenario.hpp"

namespace fastfrenet::planner {

class RoadBoundary {
 public:
  struct Options {
    /// Lanelets with any of these types are not drivable (2020a laneletType values).
    std::vector<std::string> excluded_types{"sidewalk", "crosswalk", "bicycleLane", "busStop"};
    /// Bound segments are tested in pieces of at most this length (m), so that a bound partly shared with a
    /// neighbour is split where the neighbour begins.
    double piece_length = 1.0;
    /// How far outside a bound the neighbour test probes (m).
    double probe = 0.05;
    /// Grid cell size of the segment index (m).
    double cell = 8.0;
  };

  /// Builds the boundary of the scenario's drivable lanelets. Throws InvalidInput when no lanelet is drivable.
  static RoadBoundary from_scenario(const Scenario& scenario);
  static RoadBoundary from_scenario(const Scenario& scenario, const Options& options);

  /// True when p lies in a drivable lanelet (inside or on its polygon).
  bool on_road(Point2 p) const;
  /// The first interval [t_i, t_{i+1}] in which the ego's swept box meets the road edge (interval 0 also when the
  /// first pose's centre is off the road), or nullopt when the trajectory stays on the road.
  std::optional<std::size_t> first_violation(const PoseSequence& ego) const;
  /// first_violation(ego).has_value(), for a search over many candidates that only needs the verdict: the interval
  /// `*hint` first (where the last candidate left the road: neighbours in cost order leave it alike), then the
  /// intervals from the last one back (a trajectory that leaves the road is usually off it at its end); a
  /// violation found sets `*hint`.
  bool leaves_road(const PoseSequence& ego, std::size_t* hint = nullptr) const;

  std::size_t segment_count() const noexcept { return seg_a_.size(); }
  /// The edge segments (for drawing and tests).
  std::vector<std::pair<Point2, Point2>> segments() const;

 private:
  template <class F>
  void for_cells(Point2 lo, Point2 hi, F&& f) const;
  /// Whether the sweep of boxes[i] -> boxes[i + 1] (boxes[0] alone when there is one) meets an edge segment.
  bool interval_hits(const std::vector<RoundedConvex>& boxes, std::size_t i) const;
  std::size_t cell_of(long ix, long iy) const noexcept;

  Options options_;
  std::vector<std::vector<Point2>> polygons_;  ///< drivable lanelet polygons (left bound, then right reversed)
  std::vector<Point2> poly_lo_, poly_hi_;       ///< their bounds
  std::vector<Point2> seg_a_, seg_b_;
  // Uniform grid over the map: cell -> segments and cell -> polygons (CSR).
  Point2 origin_{};
  long nx_ = 1, ny_ = 1;
  std::vector<std::uint32_t> seg_begin_, seg_index_, poly_begin_, poly_index_;
};

}  // namespace fastfrenet::planner
