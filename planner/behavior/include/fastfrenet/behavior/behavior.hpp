#pragma once
/// \file
/// Behaviour and velocity planner (paper module M2): per cycle the target speed the velocity-offset cost pulls
/// towards. It is the minimum of
///  - the cruise speed: the highest speed limit on the route (or a default), raised to the goal's velocity;
///  - each route lanelet's own speed limit where the ego is on it, and lower ones ahead braked for in time;
///  - the goal window: reach the first timed goal's region a little after its time interval opens, not before,
///    aiming goal_aim_fraction into it (its middle; its entry is what a late arrival hurries to: this one may also
///    raise the speed above cruise, up to a cap, where cruise would arrive late). The pace is the
///    speed that arrives at that time where the curve speeds and speed limits between the ego and the goal hold it
///    below the pace (and the change from the current speed at the comfortable rate), so a slow curve before the
///    goal is paid for on the straight before it, not by arriving late;
///  - following: the vehicle ahead in the ego's corridor, kept at a time gap (unless overtaking is allowed: a lane
///    beside it, left or right, exists and stays free of other traffic, oncoming included, for the whole manoeuvre;
///    a standing obstacle is waited behind only while moving traffic blocks its passing lane);
///  - stopping: at the end of the route (once no goal lies ahead before it) and before the stop line of a red (or
///    red-yellow / yellow) traffic light on the route, where a comfortable deceleration still stops the ego in time;
///  - the goal's velocity: braking on the way in so as to arrive at most at the upper end of its interval;
///  - curves: the speed at which the reference path ahead stays within a lateral acceleration and the curvature-rate
///    limit of the feasibility checks, braked for in time.
/// Approaching a goal region (goal_approach_time ahead of it and while inside it) two things change: the target
/// is raised to the goal's velocity interval where only following or the window's pace keep it below (arriving in
/// the region too slow is missing it; a leader closer than the standstill gap still wins), and where the goal
/// region lies beside the reference (recorded highway goals: a car-sized box off the lane's centre) the decision
/// carries a lateral target, the offset of the region's centre, for the distance-to-reference cost.
/// The decision names its reason and the leading vehicle, so the closed loop can record and show it.

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "fastfrenet/frame/curvilinear_frame.hpp"
#include "fastfrenet/funnel/prediction.hpp"
#include "fastfrenet/kernels/types.hpp"
#include "fastfrenet/scenario/routing.hpp"
#include "fastfrenet/scenario/scenario.hpp"

namespace fastfrenet::planner {

struct BehaviorSettings {
  double time_gap = 1.0;             ///< s: following distance per m/s of the leader
  /// s: the time gap (at most time_gap) while cruise would arrive after the goal's time window: following at
  /// time_gap there left the ego 1 to 3 steps late on two recorded highway scenes (docs/evaluation.md).
  double late_time_gap = 0.7;
  double standstill_gap = 3.0;       ///< m: bumper-to-bumper distance kept at rest
  double gap_gain = 0.3;             ///< 1/s: target-speed correction per metre of gap error
  double lookahead = 100.0;          ///< m: obstacles farther ahead (bumper to bumper) are ignored
  double corridor_margin = 0.3;      ///< m: lateral clearance beyond both half widths that still blocks
  bool overtake = true;              ///< keep the cruise speed behind a slower vehicle when its left lane is free
  double overtake_min_speed_gain = 2.0;  ///< m/s: overtake only vehicles at least this much slower than cruise
  double overtake_max_time = 15.0;   ///< s: longer manoeuvres are not started
  double overtake_safety_time = 2.0; ///< s: extra time the passing lane must stay free (each end)
  double overtake_acceleration = 2.0;  ///< m/s^2 the passing check assumes for speeding up to cruise (0: at once)
  double comfortable_deceleration = 3.0;  ///< m/s^2 for stopping at the route's end and at red lights
  /// m/s^2: the hardest braking a red light may ask for. A red light the ego can still stop for with it is never
  /// passed (the target then stops at the line); one it cannot is passed, and the cycle says so
  /// (SpeedReason::red_light_passed). A yellow light is passed when stopping would need more than twice the
  /// comfortable deceleration (it turned while the ego arrived).
  double red_light_max_deceleration = 8.0;
  double stop_margin = 1.0;          ///< m: stop this far before a stop line or the route's end
  /// Once the goal is behind (or there is no goal with a position): brake for the route's end, behind a wall there
  /// while red_light_max_deceleration can still stop the ego before it (SpeedDecision::stop_line_s).
  bool stop_at_route_end = true;
  double goal_arrival_margin = 2.0;  ///< s after the goal window opens that the arrival aims at (at most half of it)
  /// Where in the goal region the window's pace aims: 0 at its entry, 1 goal_hold_margin before its end (a goal
  /// shape's centre, where that lies farther in). A lanelet goal is often a whole lane: aiming at its entry makes
  /// the ego crawl up to it and enter at the last moment (ZAM_Tjunction-1_*: 25 m in 14.6 s across a junction,
  /// where crossing traffic meets it); aiming at its middle enters early at a brisker pace, and the wait inside
  /// the region takes up the rest. The middle leaves the most slack for being late or early.
  double goal_aim_fraction = 0.5;
  /// m before the goal region's end that the ego keeps when it is inside the region before the window opens (it
  /// slows down so as to be there, still inside, when the window opens).
  double goal_hold_margin = 1.0;
  /// s earlier than the window's aim that the ego arrives where the goal lets it wait (no velocity interval above
  /// 0): the pace to the goal lags its target, and a window of one step is missed by one step.
  double goal_early_lead = 1.0;
  /// In curves, aim the centre l^2 kappa / 8 towards the inside (at most curve_offset_max m), which centres the
  /// vehicle's box in the lane (only where no goal region sets the lateral target).
  bool curve_offset = true;
  double curve_offset_max = 0.5;
  /// Curve speed: at most sqrt(a_lat / |kappa_r|) and curve_rate_share x kappa_dot_max / |dkappa_r/ds| along the
  /// reference path ahead (so the feasibility checks can still be met there), braked for in time.
  double lateral_acceleration_max = 6.0;  ///< m/s^2 (0: no curve speed)
  double curve_rate_share = 1.0;          ///< share of the curvature-rate limit the reference may use
  /// s: how far ahead of a goal region (at the current speed, at least goal_approach_min_distance) its velocity
  /// interval and lateral position are aimed at (0: never).
  double goal_approach_time = 5.0;
  double goal_approach_min_distance = 20.0;  ///< m
  /// s: the braking towards the goal's velocity looks this far ahead at the current speed (half the horizon: the
  /// velocity-offset cost averages over it, so a target taken at the ego's position is followed late).
  double goal_velocity_preview = 1.5;
  /// s at the current speed that the braking towards the curve speeds ahead looks ahead (as goal_velocity_preview):
  /// the target at the ego's own position was followed late, and turns were entered above their curve speed.
  double curve_preview = 1.0;
};

/// Why the target speed is what it is.
enum class SpeedReason : std::uint8_t {
  cruise, goal_window, following, overtaking, route_end, red_light, goal_velocity, curve,
  goal_approach,  ///< raised to the goal's velocity interval while approaching the goal region
  speed_limit,    ///< the limit of the route lanelet here, or a lower one ahead braked for
  occlusion,      ///< able to stop before a phantom road user's conflict point (occlusion.hpp; set by the loop)
  red_light_passed,  ///< a red light too close to stop for within red_light_max_deceleration: driven through
};
std::string_view speed_reason_name(SpeedReason r) noexcept;

struct SpeedDecision {
  double target = 0.0;                 ///< m/s
  SpeedReason reason = SpeedReason::cruise;
  std::optional<ElementId> leader;     ///< the vehicle followed or overtaken
  double gap = 0.0;                    ///< m, bumper to bumper to the leader (when there is one)
  /// m: the lateral offset to aim at instead of the reference (the centre of a goal region beside it), if any.
  std::optional<double> lateral_target;
  /// Arc length of a red light's stop line, or of the route's end once no goal lies ahead, that the ego can still
  /// stop before (within red_light_max_deceleration): the closed loop puts a wall there in the funnel's collision
  /// check, so no chosen trajectory crosses it.
  std::optional<double> stop_line_s;
};

/// The behaviour planner of one planning problem: built once from the route and its frame, asked once per cycle.
class BehaviorPlanner {
 public:
  /// `skip`: obstacle ids never considered (the ego listed among the obstacles). `cruise` as described above;
  /// `cap` (>= cruise) the most the goal window may ask for to arrive in time; `kappa_dot_max` the feasibility
  /// checks' curvature-rate limit (for the curve speed).
  BehaviorPlanner(const Scenario& scenario, const PlanningProblem& problem, const Route& route,
                  const CurvilinearFrame& frame, double cruise, double cap, double ego_length, double ego_width,
                  std::vector<ElementId> skip, BehaviorSettings settings = {}, double kappa_dot_max = 0.155);

  /// The target speed at time step k for the ego at Frenet state x (its s, s_dot and d are used). `peers`: other
  /// participants at step k that are not among the scenario's obstacles (the other agents of a multi-agent run).
  SpeedDecision decide(int k, const kernels::FrenetState& x, std::span<const Peer> peers = {}) const;

  double cruise() const noexcept { return cruise_; }
  /// Where the first timed goal begins along the frame (nullopt: no timed goal with a position on the route).
  std::optional<double> goal_s() const noexcept { return goal_s_; }

 private:
  struct Other {  ///< an obstacle at step k in frame coordinates
    ElementId id = 0;
    double s = 0, d = 0, v_s = 0, half_length = 0, half_width = 0;
  };
  std::vector<Other> others_at(int k, std::span<const Peer> peers) const;
  enum class PassingLane : std::uint8_t { absent, busy, busy_standing, busy_moving, free };
  /// The lanes beside `leader` (left, either direction; right, same direction): absent; busy (passing would take
  /// too long), busy_standing (only standing obstacles are in the way) or busy_moving (other traffic, oncoming
  /// included, would be met before the ego is past the leader); or free (one of them).
  PassingLane passing_lane(const Other& leader, const std::vector<Other>& others, const kernels::FrenetState& x) const;
  /// The lowest pace v in (0, cap] at which the ego, starting at speed v0 and held below each knot interval's cap
  /// (pace_cap_) on the way, covers [s0, s1] in at most t seconds; nullopt where not even the cap does.
  std::optional<double> pace_for(double s0, double s1, double t, double v0) const;
  /// Sets approach_s_ / approach_d_ from a goal's shapes (nothing where an outline point is not cleanly on the frame).
  void goal_extent(const std::vector<Shape>& shapes);

  const Scenario* scenario_;
  const CurvilinearFrame* frame_;
  double cruise_, cap_;
  double ego_half_length_, ego_half_width_;
  std::vector<ElementId> skip_;
  BehaviorSettings settings_;
  std::vector<ElementId> route_lanelets_;
  std::optional<double> goal_s_;          ///< entry of the first timed goal
  std::optional<Interval> goal_time_;
  std::optional<Interval> goal_time_velocity_;  ///< the velocity interval of the first timed goal
  std::optional<double> arrival_s_;       ///< entry of the first goal with a position on the route
  std::optional<Interval> arrival_velocity_;
  /// The first goal with a shape (or, without one, lanelets: their outlines) on the route: its extent along the
  /// frame and, where the reference misses it, the offset of its centre.
  std::optional<Interval> approach_s_;
  std::optional<double> approach_d_;
  std::optional<Interval> goal_region_;   ///< approach_s_ where it is the first timed goal's region
  struct StopLine {
    double s = 0;
    std::vector<ElementId> lights;
  };
  std::vector<StopLine> stop_lines_;  ///< ends of route lanelets with traffic lights, in s order
  struct LimitZone {
    double s_begin = 0, s_end = 0, limit = 0;
  };
  std::vector<LimitZone> limits_;     ///< route lanelets with a speed limit, along the frame
  std::vector<double> curve_speed_;   ///< per knot of the frame's path: the curve speed there (m/s)
  std::vector<double> pace_cap_;      ///< per knot interval: the lower of the curve speeds and limits at its ends
};

/// Half extents (along, across the heading) of an obstacle's shape (a group: the union's bounding box about the
/// obstacle's centre).
std::pair<double, double> shape_half_extents(const std::vector<Shape>& shape) noexcept;

}  // namespace fastfrenet::planner
