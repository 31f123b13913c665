#pragma once
/// \file
/// Closed-loop planning over a CommonRoad scenario (the paper's planning procedure): preprocessing (route, reference
/// path, curvilinear frame, road boundary), then per time step the cycle: the ego's state into the Frenet frame,
/// sampling, the fused kernel, predictions and the obstacle stage, ordering, the funnel; the ego follows the chosen
/// trajectory for one step (CommonRoad's kinematic single-track model by default), and is judged against the scenario's real obstacles, the road and
/// the goal with CommonRoad's semantics.

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fastfrenet/behavior/behavior.hpp"
#include "fastfrenet/behavior/occlusion.hpp"
#include "fastfrenet/behavior/weight_adaptation.hpp"
#include "fastfrenet/frame/spline_fit.hpp"
#include "fastfrenet/funnel/funnel.hpp"
#include "fastfrenet/funnel/prediction.hpp"
#include "fastfrenet/kernels/obstacles.hpp"
#include "fastfrenet/kernels/types.hpp"
#include "fastfrenet/motion/sampling.hpp"
#include "fastfrenet/motion/vehicle.hpp"
#include "fastfrenet/scenario/scenario.hpp"
#include "fastfrenet/simulation/road_fit.hpp"
#include "fastfrenet/soa/schema.hpp"

namespace fastfrenet::planner {

/// How a run ended (the agent statuses of the paper).
enum class AgentStatus : std::uint8_t {
  running,
  goal_reached,             ///< inside a goal state, within its time interval
  goal_reached_faster,      ///< inside a goal state's region (velocity, orientation) before its time interval
  goal_reached_out_of_time, ///< ... after its time interval (before the time limit)
  missed_target,            ///< left the end of the route without reaching the goal
  time_limit,               ///< step > int(time_limit_factor x end of the first goal's time interval), or max_steps
  collision,                ///< the ego's box meets a real obstacle of the scenario
  off_road,                 ///< the ego's box crosses the road edge or its centre leaves the road
  error,                    ///< the planner could not go on; the message names why (no route, no trajectory, ...)
};
std::string_view status_name(AgentStatus s) noexcept;

/// The kernel and the obstacle stage as one call: sampled batch in, the batch's results (feasibility, cost terms,
/// obstacle terms, total cost) and the collision screen's verdicts out, exactly as kernels::evaluate followed by
/// kernels::evaluate_obstacle_costs (with the screen) leave them. The planner runs those two by default; another
/// backend plugs in here (the fastfrenet app's --gpu: the CUDA backend, which this library does not link).
using BatchStage = std::function<void(soa::TrajectoryBatch& batch, const kernels::ReferencePathView& path,
                                      const kernels::EvaluationSettings& settings, const kernels::ObstacleSteps& obstacles,
                                      const kernels::ObstacleCostSettings& obstacle_settings,
                                      const kernels::CollisionScreenDisks& screen,
                                      std::vector<kernels::ScreenVerdict>& verdicts)>;

struct PlannerConfig {
  int level = 2;                          ///< sampling level (2: 800 trajectories, the peer's setting)
  /// When no candidate of `level` passes the funnel (only an emergency or least-infeasible trajectory), the cycle
  /// samples again at this finer level and keeps its result if that is better (-1 or <= level: never).
  int fallback_level = 3;
  /// m/s^2: when neither level nor the last plan's continuation passes (after the first cycle), the cycle tries
  /// braking at a constant deceleration of 30 %, 60 %, then all of this (at most the vehicle's a_max), before an
  /// emergency trajectory (0: never). On the shared set 10 m/s^2 turned 4 collisions into 1 goal reached, 2 time
  /// limits and 1 late arrival (docs/evaluation.md, session 11).
  double emergency_deceleration = 10.0;
  /// The obstacle stage, the ordering and the funnel as a best-first search (planner::run_funnel_best_first): the
  /// obstacle terms of the candidates the choice needs only, the same choice as the whole-batch stages. A cycle
  /// observer still sees every candidate's exact cost (the rest runs before it is called). false: every stage over
  /// the whole batch.
  bool best_first = true;
  /// Where a goal state's time interval lies within the horizon and the cheapest safe candidate does not meet it:
  /// the cheapest safe candidate whose planned states meet it instead, if any (the cost does not know a goal's
  /// conditions: a window to the step, an orientation interval off the lane, a small box passed at speed).
  bool prefer_goal_reaching = true;
  /// With prefer_goal_reaching, where no feasible candidate of the level or the finer level that is safe meets the
  /// goal: the cheapest safe one that meets it and breaks the curvature-rate check only (the steering rate; no
  /// other check). The KS model steers towards it as fast as its steering rate allows and the next cycle plans
  /// again, so the written states stay feasible: recorded drivers turned into goal boxes faster than the sampled
  /// polynomials' curvature ramps do, while a steering-rate-limited KS vehicle still can.
  bool relaxed_goal_reaching = true;
  /// When no feasible candidate is safe (after the finer level, the last plan's continuation and the braking; not
  /// in the first cycle): the safe candidate (collision-free, on the road) among the kinematically infeasible ones
  /// of the level, the one whose first violation comes last (then the cheapest), instead of an emergency choice
  /// that collides or leaves the road. The KS model drives what its limits allow of it, and the next cycle plans
  /// again from there.
  bool safe_infeasible_fallback = true;
  SamplingSettings sampling;
  kernels::EvaluationSettings evaluation; ///< weights, limits; the grid follows sampling (dt, horizon)
  VehicleParameters vehicle;
  FunnelSettings funnel;                  ///< its ego half sizes are set from the vehicle
  UncertaintyModel uncertainty;
  /// What the predictions of recorded obstacles read: their recorded future (CommonRoad's convention, the default)
  /// or only their present state moved on (causal, as a real predictor; the funnel's collision check then uses
  /// these predictions too). The judging always uses the recorded truth.
  PredictionSource prediction = PredictionSource::recorded;
  /// A predictor of the caller's (module M4: a learned model, the Python package's callables): when set it replaces
  /// the scenario-based prediction of the costs and the risk, called once per cycle with the scenario, the cycle's
  /// step and the horizon's point count; it must return one PredictedObstacle per road user it predicts, each with
  /// exactly that many states (InvalidInput otherwise, which ends the run with status error). The funnel's hard
  /// collision check stays on the scenario's recorded future, so a wrong prediction costs comfort, not safety.
  Predictor predictor;
  BehaviorSettings behavior;
  /// Occlusion-aware planning (module M3, off by default): phantom road users where the sensor's view is blocked.
  OcclusionSettings occlusion;
  /// Weight adaptation (module M6, none by default): per cycle, before sampling, it sees the situation's features
  /// and may change that cycle's cost weights (weight_adaptation.hpp; YAML: adaptation.policy).
  WeightAdapter weight_adapter;
  /// The reference path's fit: 0.2 m from the lanes' centre lines smooths the corners of polygonal centre lines
  /// (their curvature rate otherwise breaks the feasibility checks' limit at turns; docs/evaluation.md measures it).
  SplineFitOptions fit{.tolerance = 0.2};
  /// The fitted reference moved sideways where the ego's box (as the road check places it) would leave the road
  /// following it (road_fit.hpp, with road_fit's options); false: the lanes' centre lines as fitted.
  bool fit_to_road = true;
  RoadFitOptions road_fit;
  kernels::Backend backend{kernels::Precision::float32, kernels::Isa::scalar};  ///< set to best_isa() by default()
  double default_speed = 13.89;           ///< m/s where no speed limit applies
  double time_limit_factor = 1.7;         ///< the peer's time limit
  /// A hard cap on the steps of one run (some goals allow 10,000 steps, whose 1.7-fold would be 28 simulated
  /// minutes); reaching it is time_limit as well.
  int max_steps = 1500;
  /// Steps between planning cycles (the peer replans every 3); in between the ego follows the last plan.
  int replan_interval = 1;
  /// m: beyond this lateral offset from the reference, on none of the route's lanelets, the route is planned anew
  /// from the lanelet under the ego (also when the frame cannot hold the ego's state).
  double route_replan_offset = 2.0;
  /// Lane choice: while a slower leader holds the ego back, up to this many candidate routes from the ego's
  /// position (planner::candidate_routes: they differ in where they change lanes) are asked for their behaviour
  /// decision, and one that lets the ego go faster without following becomes the route (1: the planned route only).
  int route_candidates = 3;
  double route_choice_hold = 3.0;  ///< s a chosen route is kept before the next choice
  /// s of driving at the ego's speed (at least 30 m) over which the route's reference crosses over in a planned
  /// lane change, from the ego's position (RouteOptions::lane_change_length; 0: along the whole lanelet pair).
  double lane_change_time = 4.0;
  /// How the ego follows the plan: by CommonRoad's kinematic single-track model (KS, vehicle type 2 by default)
  /// under the inputs that bring its centre closest to the plan's next pose (single_track: the states are the
  /// model's, so a KS solution file holds them and CommonRoad's feasibility check accepts them), or exactly through
  /// the planned states (perfect: for experiments; no solution file is written, the motion is no CommonRoad model).
  enum class Tracking : std::uint8_t { perfect, single_track } tracking = Tracking::single_track;
  /// Empty: the CPU backend `backend`; else this stage evaluates each cycle's batch (see BatchStage).
  BatchStage batch_stage;
  /// The peer's defaults (planning.yaml, cost weights of the paper's table), the best ISA of this machine, and the
  /// least-infeasible fallback on (the cycle records when it was used). A scenario with another time step gets a
  /// grid of that step over the same horizon.
  static PlannerConfig defaults();
};

/// One planning cycle's record.
struct CycleRecord {
  int step = 0;
  FunnelOutcome outcome = FunnelOutcome::no_solution;
  std::size_t trajectories = 0, feasible = 0, checked = 0;
  /// Of the checked: why the funnel turned them down (FunnelStatistics: a candidate that fails both checks counts
  /// for the one that ran first).
  std::size_t rejected_collision = 0, rejected_road = 0;
  /// Of the sampled trajectories: how many violate each kinematic check (soa::Check order; one trajectory may
  /// violate several), i.e. why the infeasible ones were left out.
  std::array<std::size_t, soa::kNumChecks> infeasible_by_check{};
  double total_ms = 0.0;   ///< the whole cycle
  double kernel_ms = 0.0;     ///< behaviour, sampling and the fused kernel (with a batch stage: its whole call)
  double obstacles_ms = 0.0;  ///< predictions, the checker and the obstacle stage (with a batch stage: without it)
  double predictions_ms = 0.0;  ///< of obstacles_ms: the predictions, the kernels' obstacle table and the checker
  double order_ms = 0.0, funnel_ms = 0.0;  ///< (the stage times add up both levels when the fallback level ran)
  double target_speed = 0.0;  ///< the behaviour planner's decision
  SpeedReason speed_reason = SpeedReason::cruise;
  std::optional<ElementId> leader;
  std::optional<double> lateral_target;  ///< m: the offset the distance-to-reference cost aimed at, if not 0
  bool finer_sampling = false;  ///< the fallback level was sampled too (the record's counts are the chosen batch's)
  /// PlannerConfig::prefer_goal_reaching: the chosen trajectory meets the goal where the cheapest safe one did not;
  /// goal_search_finer: the search sampled the fallback level for it (no candidate of the level met the goal).
  bool goal_reaching = false, goal_search_finer = false;
  /// PlannerConfig::safe_infeasible_fallback or relaxed_goal_reaching chose the trajectory (it breaks a kinematic
  /// check; outcome optimal).
  bool kinematics_relaxed = false;
  /// No sampled candidate passed, and the last plan's continuation (its end state from the current state) did:
  /// it is the chosen trajectory (the record's counts are those of the configured level's batch).
  bool continued_plan = false;
  /// m/s^2: nothing sampled passed, and braking straight at this constant deceleration did (0: not used).
  double emergency_braking = 0.0;
  std::size_t phantoms = 0;     ///< phantom road users added to the predictions (occlusion-aware planning)
  double risk = 0.0;            ///< the chosen trajectory's risk (collision probability x harm, module M5)
  std::array<double, soa::kNumCostTerms> weights{};  ///< the cost weights this cycle used (after any adaptation)
};

struct SimulationResult {
  AgentStatus status = AgentStatus::running;
  std::string message;        ///< why it ended (names the step, the obstacle, ...)
  int final_step = 0;
  std::vector<State> ego;     ///< the ego's states, one per step from the initial one (never empty)
  std::vector<double> ego_curvature;  ///< the path curvature at each of those states (1/m)
  /// The KS model's steering angle at each of those states (rad; with perfect tracking the one of the curvature).
  std::vector<double> ego_steering;
  std::vector<CycleRecord> cycles;
  int route_replans = 0;      ///< how often the route was planned anew from the ego's position
  int route_switches = 0;     ///< how often the lane choice took another candidate route
  /// The run ended for a reason in the scenario itself, before any planning could matter: no route reaches the
  /// goal, the goal region lies outside the lanelet network, or the initial state overlaps an obstacle, lies off
  /// the road, beyond its route's end or heads against its route. Evaluations leave these out of the success rate
  /// of reachable goals.
  bool scenario_side = false;
};

class CurvilinearFrame;

/// What one planning cycle saw and chose, for observers (visualisation, logging). Valid only during the call.
struct CycleView {
  const CycleRecord& record;
  const State& ego;                        ///< the state the cycle planned from
  soa::TrajectoryBatch& batch;             ///< evaluated, obstacle terms included (kernels::evaluate_states works)
  std::span<const std::uint32_t> order;    ///< feasible slots by cost, then infeasible ones
  const FunnelResult& funnel;              ///< the chosen trajectory in funnel.states row 0
  const CurvilinearFrame& frame;
  const kernels::EvaluationSettings& settings;
  kernels::Backend backend;
  std::span<const PredictedObstacle> predictions;  ///< what the planner assumed about the other road users
};
using CycleObserver = std::function<void(const CycleView&)>;

/// Runs the planning problem to its end: goal, collision, leaving the road, the time limit or an error. Throws
/// InvalidInput only for a bad configuration; everything scenario-side ends the run with a status and a message.
/// `on_cycle` (optional) is called after every planning cycle.
SimulationResult simulate(const Scenario& scenario, const PlanningProblem& problem, const PlannerConfig& config,
                          const CycleObserver& on_cycle = {});

}  // namespace fastfrenet::planner
