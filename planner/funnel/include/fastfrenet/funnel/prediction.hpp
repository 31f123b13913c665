#pragma once
/// \file
/// Predictions of the other traffic participants over one planning horizon (module M4 of the paper): per obstacle
/// and time step a pose, a shape and a Gaussian position covariance. Sources: the scenario's own future (ground
/// truth trajectories and occupancy sets, with a covariance that grows over the horizon), a constant-velocity /
/// constant-turn-rate model for obstacles without one, or any external predictor behind the Predictor interface.
/// to_obstacle_steps() turns them into the kernels' structure-of-arrays (validated: NaN or non-positive-definite
/// covariances are rejected with the obstacle and step named).

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fastfrenet/frame/curvilinear_frame.hpp"
#include "fastfrenet/kernels/obstacles.hpp"
#include "fastfrenet/scenario/scenario.hpp"

namespace fastfrenet::planner {

struct PredictedState {
  Point2 position{};
  double orientation = 0.0;
  double cov_xx = 0.0, cov_xy = 0.0, cov_yy = 0.0;  ///< position covariance, world frame (m^2)
};

struct PredictedObstacle {
  ElementId id = 0;
  std::string type;                  ///< CommonRoad obstacle type ("car", "pedestrian", ...)
  double length = 0.0, width = 0.0;  ///< bounding box of the shape (m)
  double mass = 0.0;                 ///< kg, for the harm model
  bool vulnerable = false;           ///< pedestrian, bicycle, motorcycle: their own injury model
  /// One entry per step of the horizon; nullopt where the obstacle is not there.
  std::vector<std::optional<PredictedState>> states;
};

/// How the scenario-based predictor spreads its predictions: the standard deviation along the obstacle's heading
/// grows as sigma0 + growth t, the one across it is lateral_ratio times that.
struct UncertaintyModel {
  double sigma0 = 0.3;        ///< m at t = 0
  double growth = 0.5;        ///< m/s
  double lateral_ratio = 0.5;
};

/// Anything that predicts: given the scenario, the current time step, the number of steps and dt, it returns one
/// PredictedObstacle per participant. The planner calls it once per cycle.
using Predictor = std::function<std::vector<PredictedObstacle>(const Scenario&, int step, std::size_t steps)>;

/// What predict_from_scenario reads of a recorded obstacle. `recorded`: the file's future (CommonRoad's convention:
/// a scenario's trajectories are the prediction). `present`: only what has been seen by the current step, as a
/// real predictor would: its state now, moved at constant velocity and the turn rate of its last step (causal;
/// obstacles that appear later are not predicted, set-based predictions stay as given).
enum class PredictionSource : std::uint8_t { recorded, present };

/// The scenario's future as the prediction: an obstacle's trajectory or occupancy sets where it has them (the
/// centre of the occupied region, with the region's extent added to the covariance), its initial state moved at
/// constant velocity and turn rate where it has neither, static obstacles in place; the covariance grows by `u`.
/// With PredictionSource::present a recorded trajectory is replaced by its current state moved on (see above).
/// Environment and phantom obstacles are not predicted (they are static shapes in the collision check).
std::vector<PredictedObstacle> predict_from_scenario(const Scenario& scenario, int step, std::size_t steps,
                                                     const UncertaintyModel& u = {},
                                                     PredictionSource source = PredictionSource::recorded);

/// Sets p's covariance to the model's at tau seconds ahead, oriented along p.orientation.
void grown_covariance(PredictedState& p, double tau, const UncertaintyModel& u);

/// Constant velocity and turn rate from a state (used by predict_from_scenario where no future is given).
std::vector<std::optional<PredictedState>> constant_turn_rate(const State& s, int step, std::size_t steps,
                                                              double dt, const UncertaintyModel& u);

/// A plan as a prediction over `steps` steps of dt: step i is plan[first + i] (position and heading) while the plan
/// lasts, then the plan's last state moved on at its velocity along its heading; the covariance grows by `u` from
/// the first step as for the scenario's future (a plan is an intention, not a certainty).
std::vector<std::optional<PredictedState>> predict_along_plan(std::span<const CartesianState> plan, std::size_t first,
                                                              std::size_t steps, double dt, const UncertaintyModel& u);

/// A traffic participant that is not among the scenario's obstacles: another planning agent of a multi-agent
/// simulation (multi_agent.hpp), as the others see it at one time step. `now` is its state at that step (the
/// collision and road judging use it), `prediction` what it is expected to do over the horizon from that step
/// (states[0] is `now`): the planners add it to their predictions, collision checks and behaviour decisions.
struct Peer {
  State now;
  PredictedObstacle prediction;
};

/// Mass and vulnerability of a CommonRoad obstacle type (car 1500 kg, truck/bus 10-20 t, pedestrian 75 kg, ...).
void type_properties(const std::string& type, double& mass, bool& vulnerable);

/// The kernels' prediction table for these obstacles on `steps` points (prepared; throws InvalidInput naming
/// the obstacle id and step for a non-finite position or a covariance that is not positive definite).
kernels::ObstacleSteps to_obstacle_steps(const std::vector<PredictedObstacle>& obstacles, std::size_t steps);

}  // namespace fastfrenet::planner
