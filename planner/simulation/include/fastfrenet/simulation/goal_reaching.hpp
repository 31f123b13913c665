#pragma once
/// \file
/// Which planned candidates meet a goal state within their horizon (PlannerConfig::prefer_goal_reaching): the
/// cost does not know the goal's conditions (a time window to the step, an orientation interval off the lane's
/// direction, a small box passed at speed), so where the cheapest safe candidate does not meet them and another
/// safe one does, the closed loop takes that one.

#include <cstdint>
#include <span>
#include <vector>

#include "fastfrenet/scenario/scenario.hpp"
#include "fastfrenet/soa/point_states.hpp"

namespace fastfrenet::planner {

/// The problem with every goal's lanelets given as polygon shapes (their outlines, lanelet_polygon): the same
/// goal for goal_reached, without building the outlines at every test.
PlanningProblem with_lanelet_outlines(const PlanningProblem& problem, const Scenario& scenario);

/// Whether some goal state's time interval meets steps [k + 1, k + points - 1] (a goal without one always does).
bool goal_time_within(const PlanningProblem& problem, int k, std::size_t points);

/// The smallest distance from p to a goal state's region (m; 0 inside one, or for a goal without a position): a
/// shape's circumscribed circle, a lanelet's outline. With goal_time_within, what decides whether a search can
/// find a candidate that meets the goal.
double goal_distance(const PlanningProblem& problem, const Scenario& scenario, Point2 p);

/// Whether row `row` of `states` (point i at step k + i) meets a goal state of `problem` at some point i >= 1, as
/// the closed loop judges a state: the planned centre, the body's heading (the planned course less the sideslip
/// asin(b kappa), `b` the planned point's distance ahead of the rear axle, 0 without the KS model) and speed.
/// `lag` > 0: a vehicle `lag` steps behind the plan must meet it too (the plan's point i - lag at step k + i, for
/// some i >= lag + 1): the vehicle that follows the plan may arrive a step after it. In a time interval of several
/// steps that is a point inside its end; in an interval of one step a plan that is in the region a step early.
bool states_reach_goal(const soa::PointStates& states, std::size_t row, const PlanningProblem& problem,
                       const Scenario& scenario, int k, double b, int lag = 0);

/// The first point i >= 1 of row `row` that meets a goal state at step k + i (judged as states_reach_goal judges
/// it, on time); -1 where none does.
int first_goal_point(const soa::PointStates& states, std::size_t row, const PlanningProblem& problem,
                     const Scenario& scenario, int k, double b);

/// Whether row `row` breaks the curvature-rate limit |kappa_i - kappa_{i-1}| / dt <= kappa_dot_max at most in an
/// initial run of points (1 .. m) and at none of the points after it up to point `until`: a plan that asks for
/// faster steering than the vehicle has only at its start, which a steering-rate-limited vehicle follows late and
/// then catches up with, unlike one that asks for it on the way (relaxed_goal_reaching).
bool curvature_rate_only_at_start(const soa::PointStates& states, std::size_t row, double kappa_dot_max, double dt,
                                  std::size_t until);

}  // namespace fastfrenet::planner
