#pragma once
/// \file
/// Internal to the closed loop: one planning agent stepped through time. simulate() runs one of them to the end;
/// the multi-agent simulation steps many in lockstep, each seeing the others as Peers. Per step the agent judges
/// the state it has reached (collision, road, goal, time limit), plans when a cycle is due and follows its plan
/// for one step.

#include <optional>
#include <span>
#include <vector>

#include "fastfrenet/funnel/road_boundary.hpp"
#include "fastfrenet/kernels/evaluate.hpp"
#include "fastfrenet/kernels/ordering.hpp"
#include "fastfrenet/simulation/closed_loop.hpp"
#include "route_keeper.hpp"

namespace fastfrenet::planner {

/// The ego itself may be listed among the dynamic obstacles (same initial time, position and heading): those ids
/// are left out of every check. Static obstacles are never skipped.
std::vector<ElementId> ego_duplicates(const Scenario& scenario, const PlanningProblem& problem);

class ClosedLoopAgent {
 public:
  /// Validates the configuration (InvalidInput) and runs the preprocessing: route, reference path, frame, road.
  /// What fails there scenario-side ends the run at once (running() is false, the result says why). `skip`:
  /// obstacle ids left out of every check besides the ego's own duplicates (the other agents' recorded drives).
  ClosedLoopAgent(const Scenario& scenario, const PlanningProblem& problem, const PlannerConfig& config,
                  std::span<const ElementId> skip = {});
  ClosedLoopAgent(const ClosedLoopAgent&) = delete;  // its route keeper points into it
  ClosedLoopAgent& operator=(const ClosedLoopAgent&) = delete;

  bool running() const noexcept { return result_.status == AgentStatus::running; }
  /// One time step: the state reached is judged (against the scenario and `peers`' states now), a cycle planned
  /// when due (with `peers` added to the predictions, the checks and the behaviour decision), and the plan followed
  /// to the next step. Does nothing once the run has ended.
  void step(std::span<const Peer> peers = {}, const CycleObserver& on_cycle = {});

  int time_step() const noexcept { return k_; }
  const CartesianState& pose() const noexcept { return ego_; }
  /// The current plan from the current state on (empty before the first cycle).
  std::span<const CartesianState> plan_ahead() const noexcept;
  const PlannerConfig& config() const noexcept { return cfg_; }
  const SimulationResult& result() const noexcept { return result_; }
  SimulationResult take_result() { return std::move(result_); }

 private:
  struct Evaluated {  ///< a cycle's evaluated batch (kept across cycles: nothing allocates once warm)
    soa::TrajectoryBatch batch;
    std::vector<std::uint32_t> order;
    std::vector<kernels::ScreenVerdict> verdicts;
    FunnelResult funnel;
    kernels::ObstacleStage stage;  ///< the best-first search's (PlannerConfig::best_first)
    bool partial = false;          ///< the search left blocks out: their costs are the kernel's lower bounds
  };
  void stop(AgentStatus status, std::string message, bool scenario_side = false);
  /// The planning cycle at step k from x0; false when the run ended in it.
  bool cycle(const State& st, kernels::FrenetState& x0, std::span<const Peer> peers, const CycleObserver& on_cycle);
  /// Every candidate's exact cost and screen verdict and the full order, where the best-first search left some out.
  void complete(Evaluated& e);
  enum class GoalSearch : std::uint8_t {
    met,       ///< the choice meets the goal (also a step late where another candidate cannot do better): kept
    replaced,  ///< another safe candidate meets it (better): now e's choice
    missed,    ///< neither: nothing of this batch meets the goal
  };
  /// PlannerConfig::prefer_goal_reaching on e's optimal choice at step k (goal_reaching.hpp): every candidate's
  /// exact cost first (the search's rest), then the states of the feasible ones the screen does not reject, and
  /// the funnel over those that meet a goal state, those that meet it also a step late first. `relaxed`: the
  /// candidates that break the curvature-rate check only, instead of the feasible ones (relaxed_goal_reaching).
  GoalSearch prefer_goal_reaching(Evaluated& e, int k, const FunnelWorld& world, bool relaxed = false);
  /// PlannerConfig::safe_infeasible_fallback on e (the level's batch): true when a safe infeasible candidate was
  /// found (then e's choice, outcome optimal).
  bool safe_infeasible(Evaluated& e, const FunnelWorld& world);

  const Scenario* scenario_;
  const PlanningProblem* problem_;
  PlanningProblem goal_problem_;  ///< *problem_ with its goal lanelets as outlines (with_lanelet_outlines)
  PlannerConfig cfg_;
  SimulationResult result_;
  std::optional<RouteKeeper> keeper_;
  std::optional<RoadBoundary> road_;
  std::optional<OccupancyCache> occupancy_;  ///< the scenario's obstacle pieces per step, shared by the cycles
  std::optional<CollisionChecker> checker_;   ///< the cycle's collision checker, rebuilt in place each cycle
  std::vector<ElementId> skip_;
  /// Predicting from the present: the recorded drives (checked by their predictions), and skip_ with them.
  std::vector<ElementId> unseen_drives_, checker_skip_;
  int limit_ = 0;
  kernels::EvaluationSettings settings_;
  FunnelSettings funnel_settings_;
  kernels::ObstacleCostSettings cost_settings_;
  kernels::Executor executor_{1};
  kernels::OrderingWorkspace ordering_;
  Evaluated primary_, finer_, continuation_, braking_;
  soa::PointStates goal_states_;            ///< prefer_goal_reaching's candidate states (memory kept)
  /// Candidate slots of prefer_goal_reaching and safe_infeasible, and the goal search's two tiers (memory kept).
  std::vector<std::uint32_t> candidate_slots_, goal_also_late_, goal_on_time_;
  std::vector<std::uint8_t> goal_tier_;                                ///< per slot (prefer_goal_reaching)
  std::vector<std::pair<int, std::uint32_t>> infeasible_;              ///< safe_infeasible's ordering keys
  /// The end state of the last optimal plan (velocity mode), and the route's replans + switches when it was made:
  /// a cycle in which no sampled candidate passes tries that plan's continuation (its end state, the time since
  /// taken off its end time) before an emergency trajectory. Empty after an emergency or on another frame.
  std::optional<EndState> last_end_;
  int last_end_frame_ = 0;
  int k_ = 0;
  CartesianState ego_;
  std::optional<double> s_hint_;
  std::optional<std::vector<CartesianState>> plan_;  ///< the last chosen trajectory, one state per point
  std::size_t since_plan_ = 0;                       ///< steps followed since it was planned
  /// With the KS model: the vehicle as CommonRoad sees it (centre position, body heading, rear-axle speed,
  /// steering angle); ego_ is its centre's course, speed and path curvature, which the planner plans from.
  SingleTrackState body_;
  /// The step at which the ego first met a goal state's region, orientation and velocity before its time interval.
  std::optional<int> early_since_;
};

}  // namespace fastfrenet::planner
