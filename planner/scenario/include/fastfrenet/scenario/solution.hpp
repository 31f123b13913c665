#pragma once
/// \file
/// CommonRoad solution files (CommonRoadSolution schema): the ego trajectory per planning problem as kinematic
/// single-track (KS) states of vehicle type 2, so CommonRoad's own tools can check FastFrenet's results.

#include <span>
#include <string>
#include <vector>

#include "fastfrenet/scenario/scenario.hpp"

namespace fastfrenet::planner {

/// A KS state: position of the vehicle centre (CommonRoad's convention for states and solutions).
struct KsState {
  int time_step = 0;
  double x = 0.0, y = 0.0;
  double steering_angle = 0.0;  ///< rad, atan(wheelbase * curvature) for a planned path
  double velocity = 0.0;
  double orientation = 0.0;
};

struct SolutionTrajectory {
  ElementId planning_problem = 0;
  std::vector<KsState> states;
};

/// The solution document: <CommonRoadSolution benchmark_id="KS2:<cost_id>:<scenario id>:<version>" ...> with one
/// <ksTrajectory planningProblem="id"> per trajectory. `computation_time`: the planning time in seconds, which
/// CommonRoad's solution reader requires to be positive. Throws InvalidInput for an empty trajectory, a planning
/// problem the scenario does not have, non-consecutive time steps, non-finite values, an unknown cost function or
/// a computation time that is not finite and > 0.
std::string write_solution(const Scenario& scenario, std::span<const SolutionTrajectory> trajectories,
                           const std::string& cost_id, double computation_time);

}  // namespace fastfrenet::planner
