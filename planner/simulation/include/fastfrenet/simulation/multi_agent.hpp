#pragma once
/// \file
/// Multi-agent simulation (paper module M8): several planning agents drive in one scenario at once, each with its
/// own FastFrenet planner, route and vehicle, stepped in lockstep. Typical use: the scenario's recorded vehicles
/// are replaced by agents that react (each drives from its recorded initial state to where its recording ends),
/// with or without the scenario's own ego vehicle (its planning problems), while the remaining obstacles play
/// back as recorded.
///
/// Per time step every agent sees the others as they are at that step and as their last plans say they will go
/// (planner::Peer: the plan, then its last velocity held, with the prediction uncertainty of that agent's planner):
/// the others enter its predictions (the collision-probability cost), its collision checks and its behaviour
/// planner (leaders, passing lanes). Every agent is judged as the single-agent closed loop judges the ego
/// (collision with the scenario's obstacles and with the other agents, road, goal, time limit). An agent that has
/// ended, for any reason, leaves the scenario after its final step, as a recorded obstacle does after its last
/// state; agents enter at their initial time step. The agents of one step plan in parallel from the same snapshot,
/// so the result does not depend on the thread count.

#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fastfrenet/scenario/scenario.hpp"
#include "fastfrenet/simulation/closed_loop.hpp"

namespace fastfrenet::planner {

/// One agent of a multi-agent run.
struct AgentSpec {
  ElementId id = 0;                   ///< the obstacle's id, or the planning problem's for the ego
  std::optional<ElementId> obstacle;  ///< the obstacle it replaces (its recorded drive is left out of every check)
  std::string type = "car";           ///< CommonRoad obstacle type, for the others' cost terms (mass)
  PlanningProblem problem;
  PlannerConfig config;               ///< config.vehicle.length / width: the agent's size
};

/// How a recorded drive becomes an agent's planning problem: the initial state is the obstacle's; the goal a
/// rectangle `goal_length` x `goal_width` about its last recorded position on a lanelet (recordings often leave
/// the map at their end), along its heading there, within `goal_orientation_tolerance` of that heading, and within
/// `goal_time_slack` of that state's step (arriving earlier counts as goal_reached_faster). The behaviour
/// planner's goal window then keeps the agent near its recorded pace.
struct AgentGoalSettings {
  double goal_length = 10.0;                ///< m
  double goal_width = 4.0;                  ///< m (about a lane)
  double goal_orientation_tolerance = 0.5;  ///< rad either side
  double goal_time_slack = 3.0;             ///< s either side of the last recorded step
  double min_travel = 10.0;  ///< m: recordings whose ends are closer than this (standing vehicles) are not agents
  double min_duration = 2.0; ///< s: shorter recordings are not agents
};

/// The agent that drives `obstacle`'s recorded route, planned with `base` (its vehicle resized to the obstacle's
/// shape). nullopt, with the reason in `why` if given, for what the planner cannot stand in for: not a dynamic
/// obstacle with a trajectory, not a road vehicle (car, truck, bus, taxi, priorityVehicle, motorcycle), a shape
/// without extent, a recording never on a lanelet, too short or standing still.
std::optional<AgentSpec> agent_from_obstacle(const Scenario& scenario, const Obstacle& obstacle,
                                             const PlannerConfig& base, const AgentGoalSettings& goals = {},
                                             std::string* why = nullptr);

/// The agents of a scenario: its planning problems (if `planning_problems`), then the dynamic obstacles named in
/// `obstacles` (empty: every one agent_from_obstacle accepts; a named one it refuses is an InvalidInput naming
/// the reason, an unknown id too). An obstacle that is the ego's duplicate (listed at the ego's initial state)
/// never becomes a second agent, nor one whose id a planning problem already has (non-conforming files reuse ids).
std::vector<AgentSpec> scenario_agents(const Scenario& scenario, const PlannerConfig& base, bool planning_problems,
                                       std::span<const ElementId> obstacles = {}, const AgentGoalSettings& goals = {});

struct MultiAgentResult {
  std::vector<ElementId> ids;              ///< the agents, in the order given
  std::vector<SimulationResult> results;   ///< one per agent
  int first_step = 0, last_step = 0;       ///< the simulated time steps
  std::size_t cycles = 0;                  ///< planning cycles of all agents together
  double wall_ms = 0.0;
};

/// One step of a multi-agent run as observers see it (visualisation, logging); valid only during the call.
struct AgentsStepView {
  int step = 0;
  std::span<const Peer> agents;          ///< every agent present at the step: its state and its plan ahead
  std::span<const ElementId> replaced;   ///< the recorded obstacles the agents stand in for (not there)
};
using AgentsObserver = std::function<void(const AgentsStepView&)>;

/// Runs the agents until every one has ended. `threads` (0: every core) plan the agents of a step in parallel;
/// `on_step` (optional) sees every step before the agents plan it. Throws InvalidInput for a bad configuration
/// (as simulate), duplicate agent ids, or agents whose planners use different time steps.
MultiAgentResult simulate_agents(const Scenario& scenario, std::span<const AgentSpec> agents, int threads = 0,
                                 const AgentsObserver& on_step = {});

}  // namespace fastfrenet::planner
