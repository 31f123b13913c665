#pragma once
/// \file
/// Goal semantics of CommonRoad, as commonroad-io defines them (planning/goal.py, common/util.py,
/// geometry/shape.py): closed intervals, wrap-safe angle intervals, boundary-inclusive shapes, the vehicle centre
/// as the position, OR over the goal states of a planning problem.

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fastfrenet/scenario/scenario.hpp"

namespace fastfrenet::planner {

/// commonroad-io AngleInterval.contains: 0 <= wrap(x - start) <= wrap(end - start), wrap into [-pi, pi).
bool angle_interval_contains(const Interval& interval, double angle) noexcept;

/// Point in a world-frame shape, boundary included (rectangle with centre and orientation, circle, polygon).
bool shape_contains(const Shape& shape, Point2 p) noexcept;

/// Point in a polygon (open or closed vertex list), boundary included.
bool polygon_contains(std::span<const Point2> polygon, Point2 p) noexcept;

/// The lanelet's polygon as commonroad-io builds it: right bound followed by the reversed left bound.
std::vector<Point2> lanelet_polygon(const Lanelet& lanelet);

/// One goal state: time (closed), position (any shape or any referenced lanelet contains the centre),
/// orientation (angle interval) and velocity (closed); absent parts do not constrain.
bool goal_state_reached(const GoalState& goal, const Scenario& scenario, const State& state);

/// OR over the planning problem's goal states (false when it has none).
bool goal_reached(const PlanningProblem& problem, const Scenario& scenario, const State& state);

/// Whether the ego could be inside some goal state's position while on the road: a goal state without a position
/// or with lanelets qualifies, a shape where some lanelet contains one of its points (its centre, its corners or
/// vertices, and interior points at most 0.5 m apart). False means every goal region lies outside the lanelet
/// network (a parking bay drawn beside the lanes): under CommonRoad's road compliance it cannot be reached.
bool goal_on_road(const PlanningProblem& problem, const Scenario& scenario);

/// Why no state of any run can meet a goal of `problem`, or nullopt when one may: no goal state at all, or every
/// goal state has a condition no state at or after the initial one meets (its time interval ends before the
/// initial time step; its velocity interval lies above `v_max`, the vehicle's top speed, or below 0). The message
/// names each goal's reason (goal 1, goal 2, ... in the file's order). The closed loop ends such a problem at once
/// as scenario-side.
std::optional<std::string> unreachable_goal(const PlanningProblem& problem, double v_max);

}  // namespace fastfrenet::planner
