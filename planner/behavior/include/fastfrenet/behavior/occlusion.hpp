#pragma once
/// \file
/// Occlusion-aware planning (paper module M3): what the ego's sensor sees from where it is, and phantom road users
/// placed where the unseen area meets the ego's way, for the planner to drive as if they might be there.
///
/// The visible area is ray-cast from the ego's position against the outlines of every obstacle at the current
/// step (vehicles, parked cars, buildings, the other agents), up to a sensor range. Two kinds of phantoms:
///  - a pedestrian on each side of the reference path: the nearest point ahead, beside the ego's lane (offsets
///    pedestrian_min_offset .. pedestrian_max_offset), that lies within range but in an obstacle's shadow (behind
///    a parked car, a building's corner) and off the carriageway (outside every lanelet, or on a sidewalk or
///    crosswalk lanelet: a pedestrian does not wait between the cars of the next lane); it walks across the path
///    at pedestrian_speed;
///  - a vehicle on each lanelet that crosses the route ahead or merges into it: the first point upstream of the
///    conflict, along that lane, that cannot be seen (shadowed or out of range); it drives the lane at its speed
///    limit (or vehicle_speed) through the conflict.
/// The closed loop adds the phantoms to the predictions (the obstacle cost terms, the emergency risk), not to the
/// collision check, and caps the target speed so that the ego can still stop before the conflict point of a
/// pedestrian or crossing phantom when it could be there before the ego has passed (SpeedReason::occlusion;
/// merging traffic yields, so merge phantoms only count in the costs).

#include <cstddef>
#include <span>
#include <vector>

#include "fastfrenet/frame/curvilinear_frame.hpp"
#include "fastfrenet/funnel/prediction.hpp"
#include "fastfrenet/kernels/types.hpp"
#include "fastfrenet/scenario/scenario.hpp"

namespace fastfrenet::planner {

struct OcclusionSettings {
  bool enabled = false;           ///< off by default: the peer plans without occlusions
  double sensor_range = 60.0;     ///< m
  int rays = 720;                 ///< rays over the full circle (0.5 degrees each)
  double lookahead = 50.0;        ///< m along the reference path ahead of the ego
  double spacing = 1.0;           ///< m between candidate points
  bool pedestrians = true;
  double pedestrian_min_offset = 2.0;  ///< m from the reference: the edge of the ego's lane
  double pedestrian_max_offset = 6.0;  ///< m: how far beside the road a hidden pedestrian is looked for
  double pedestrian_speed = 1.5;       ///< m/s
  bool vehicles = true;
  double vehicle_lookback = 40.0;      ///< m upstream of a conflict along the crossing lane
  double vehicle_speed = 8.33;         ///< m/s on lanes without a speed limit
  bool speed_cap = true;               ///< drive so as to stop before a phantom's conflict point in time
  double deceleration = 3.0;           ///< m/s^2 the speed cap allows
  double margin = 1.0;                 ///< m before the conflict point; s of extra time for the phantom to arrive
};

/// Throws InvalidInput naming the setting that is out of range.
void validate(const OcclusionSettings& s);

/// The area visible from `origin`: per ray (`rays` evenly spaced angles from 0) the distance to the first blocking
/// outline, at most `range`.
class VisibleArea {
 public:
  /// `blockers`: closed outlines (polygons, any orientation) that block the view; the origin itself should not
  /// lie inside one (such an outline is ignored).
  VisibleArea(Point2 origin, std::span<const std::vector<Point2>> blockers, double range, int rays);
  /// Within range and not behind a blocker (up to the ray's angular resolution: the nearer of the two rays that
  /// bracket the point decides).
  bool visible(Point2 p) const noexcept;
  bool in_range(Point2 p) const noexcept;
  /// Inside one of the blockers (a point there is not visible, but nothing hides there either).
  bool inside_blocker(Point2 p) const noexcept;
  Point2 origin() const noexcept { return origin_; }
  /// The boundary, one vertex per ray (for drawing).
  std::vector<Point2> outline() const;

 private:
  Point2 origin_;
  double range_;
  std::vector<double> free_;  ///< per ray
  std::vector<std::vector<Point2>> blockers_;
};

/// The outlines that block the view at time step k: every obstacle's occupancy there (static, dynamic and
/// environment obstacles; circles as 12-gons), except the ids in `skip`, and the peers' boxes.
std::vector<std::vector<Point2>> view_blockers(const Scenario& scenario, int k, std::span<const ElementId> skip,
                                               std::span<const Peer> peers = {});

struct Phantom {
  PredictedObstacle prediction;  ///< its motion over the horizon (id kPhantomIdBase + n)
  double conflict_s = 0.0;       ///< along the frame: where it would cross the ego's path
  double distance = 0.0;         ///< m it travels to the centre of the ego's path there
  double speed = 0.0;            ///< m/s
  bool merges = false;           ///< joins the route from a side lane (it yields: no speed cap for it)
};
inline constexpr ElementId kPhantomIdBase = 4000000000u;

/// The phantom road users for the ego at Frenet state `ego` on `frame` (the route's reference path, `route` its
/// lanelets) at time step k, predicted over `steps` steps of dt with the uncertainty model `u`.
std::vector<Phantom> phantom_road_users(const Scenario& scenario, const CurvilinearFrame& frame,
                                        std::span<const ElementId> route, const kernels::FrenetState& ego,
                                        const VisibleArea& visible, const OcclusionSettings& settings,
                                        std::size_t steps, double dt, const UncertaintyModel& u);

/// The highest speed from which the ego (at s, speed v, half length and width as given) still stops
/// `margin` before the conflict point of every phantom that could arrive before the ego has passed it at speed v
/// (+inf when none constrains). Merging phantoms, and conflicts that begin before the ego's front (beside it:
/// stopping would not help), do not constrain.
double occlusion_speed_cap(std::span<const Phantom> phantoms, double s, double v, double half_length,
                           double half_width, const OcclusionSettings& settings);

}  // namespace fastfrenet::planner
