#include "fastfrenet/simulation/multi_agent.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "fastfrenet/behavior/behavior.hpp"
#include "fastfrenet/funnel/prediction.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/executor.hpp"
#include "fastfrenet/scenario/routing.hpp"
#include "closed_loop_agent.hpp"

namespace fastfrenet::planner {
namespace {

bool road_vehicle(const std::string& type) {
  return type == "car" || type == "truck" || type == "bus" || type == "taxi" || type == "priorityVehicle" ||
         type == "motorcycle";
}

/// How the others see agent `a` at its current step: its state now and its plan ahead (before its first plan:
/// constant velocity and turn rate from now), over `steps` steps.
Peer snapshot(const ClosedLoopAgent& a, const AgentSpec& spec, std::size_t steps, double dt) {
  const CartesianState& c = a.pose();
  Peer p;
  p.now.time_step = a.time_step();
  p.now.position = {c.x, c.y}, p.now.orientation = c.heading, p.now.velocity = c.velocity;
  p.now.acceleration = c.acceleration, p.now.yaw_rate = c.velocity * c.curvature;
  PredictedObstacle& o = p.prediction;
  o.id = spec.id, o.type = spec.type;
  o.length = a.config().vehicle.length, o.width = a.config().vehicle.width;
  type_properties(o.type, o.mass, o.vulnerable);
  const std::span<const CartesianState> plan = a.plan_ahead();
  o.states = plan.empty() ? constant_turn_rate(p.now, p.now.time_step, steps, dt, a.config().uncertainty)
                          : predict_along_plan(plan, 0, steps, dt, a.config().uncertainty);
  if (o.states[0]) o.states[0]->position = p.now.position, o.states[0]->orientation = p.now.orientation;
  return p;
}

}  // namespace

std::optional<AgentSpec> agent_from_obstacle(const Scenario& scenario, const Obstacle& o, const PlannerConfig& base,
                                             const AgentGoalSettings& g, std::string* why) {
  auto refuse = [&](std::string reason) -> std::optional<AgentSpec> {
    if (why) *why = "obstacle " + std::to_string(o.id) + ": " + std::move(reason);
    return std::nullopt;
  };
  if (o.role != Obstacle::Role::dynamic_obstacle || !o.initial || o.trajectory.empty())
    return refuse("not a dynamic obstacle with a recorded trajectory");
  if (!road_vehicle(o.type)) return refuse("type '" + o.type + "' is not a road vehicle");
  const auto [hl, hw] = shape_half_extents(o.shape);
  if (!(hl > 0.0 && hw > 0.0 && std::isfinite(hl) && std::isfinite(hw))) return refuse("its shape has no extent");
  const State& first = *o.initial;
  // Recorded vehicles often drive off the mapped area at the end: the goal is the last recorded state on a lanelet.
  const auto on_road = std::find_if(o.trajectory.rbegin(), o.trajectory.rend(),
                                    [&](const State& st) { return !lanelets_at(scenario, st.position).empty(); });
  if (on_road == o.trajectory.rend()) return refuse("its recording never lies on a lanelet");
  const State& last = *on_road;
  if ((last.time_step - first.time_step) * scenario.dt < g.min_duration) return refuse("its recording is too short");
  if (std::hypot(last.position.x - first.position.x, last.position.y - first.position.y) < g.min_travel)
    return refuse("it moves less than " + std::to_string(g.min_travel) + " m");
  AgentSpec a;
  a.id = o.id, a.obstacle = o.id, a.type = o.type;
  a.problem.id = o.id;
  a.problem.initial = first;
  GoalState goal;
  const int slack = static_cast<int>(std::lround(g.goal_time_slack / scenario.dt));
  goal.time_step = Interval{static_cast<double>(std::max(first.time_step + 1, last.time_step - slack)),
                            static_cast<double>(last.time_step + slack)};
  goal.orientation = Interval{last.orientation - g.goal_orientation_tolerance, last.orientation + g.goal_orientation_tolerance};
  Shape box;
  box.kind = Shape::Kind::rectangle;
  box.length = g.goal_length, box.width = g.goal_width, box.orientation = last.orientation, box.center = last.position;
  goal.position.push_back(box);
  a.problem.goals.push_back(goal);
  a.config = base;
  a.config.vehicle.length = 2.0 * hl, a.config.vehicle.width = 2.0 * hw;
  return a;
}

std::vector<AgentSpec> scenario_agents(const Scenario& scenario, const PlannerConfig& base, bool planning_problems,
                                       std::span<const ElementId> obstacles, const AgentGoalSettings& goals) {
  std::vector<AgentSpec> out;
  std::vector<ElementId> ego_copies;
  if (planning_problems)
    for (const PlanningProblem& p : scenario.planning_problems) {
      AgentSpec a;
      a.id = p.id, a.problem = p, a.config = base;
      out.push_back(std::move(a));
      for (ElementId id : ego_duplicates(scenario, p)) ego_copies.push_back(id);
    }
  auto is_copy = [&](ElementId id) { return std::find(ego_copies.begin(), ego_copies.end(), id) != ego_copies.end(); };
  // Some files reuse a planning problem's id for an obstacle: one id cannot name two agents.
  auto clashes = [&](ElementId id) {
    return std::any_of(out.begin(), out.end(), [&](const AgentSpec& a) { return a.id == id; });
  };
  if (obstacles.empty()) {
    for (const Obstacle& o : scenario.obstacles)
      if (!is_copy(o.id) && !clashes(o.id))
        if (auto a = agent_from_obstacle(scenario, o, base, goals)) out.push_back(std::move(*a));
    return out;
  }
  for (ElementId id : obstacles) {
    const auto it = std::find_if(scenario.obstacles.begin(), scenario.obstacles.end(), [&](const Obstacle& o) { return o.id == id; });
    if (it == scenario.obstacles.end()) throw InvalidInput("agents: no obstacle " + std::to_string(id) + " in the scenario");
    if (is_copy(id)) throw InvalidInput("agents: obstacle " + std::to_string(id) + " is the ego vehicle's own copy");
    if (clashes(id)) throw InvalidInput("agents: obstacle " + std::to_string(id) + " has the id of another agent");
    std::string why;
    auto a = agent_from_obstacle(scenario, *it, base, goals, &why);
    if (!a) throw InvalidInput("agents: " + why);
    out.push_back(std::move(*a));
  }
  return out;
}

MultiAgentResult simulate_agents(const Scenario& scenario, std::span<const AgentSpec> specs, int threads,
                                 const AgentsObserver& on_step) {
  const auto t0 = std::chrono::steady_clock::now();
  MultiAgentResult out;
  std::vector<ElementId> replaced;  // recorded drives the agents stand in for (left out of every agent's checks)
  for (std::size_t i = 0; i < specs.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j)
      if (specs[j].id == specs[i].id) throw InvalidInput("agents: id " + std::to_string(specs[i].id) + " is given twice");
    if (specs[i].obstacle) replaced.push_back(*specs[i].obstacle);
    for (ElementId id : ego_duplicates(scenario, specs[i].problem)) replaced.push_back(id);  // the ego's own copy
    out.ids.push_back(specs[i].id);
  }
  std::vector<std::unique_ptr<ClosedLoopAgent>> agents;
  for (const AgentSpec& s : specs) agents.push_back(std::make_unique<ClosedLoopAgent>(scenario, s.problem, s.config, replaced));
  std::size_t steps = 0;  // the longest horizon: every agent cuts the others' predictions to its own
  for (const auto& a : agents) {
    if (std::abs(a->config().sampling.dt - agents.front()->config().sampling.dt) > 1e-12)
      throw InvalidInput("agents: every agent's planner must use the same time step");
    steps = std::max(steps, a->config().evaluation.grid.points);
  }
  int k = std::numeric_limits<int>::max();
  for (const AgentSpec& s : specs) k = std::min(k, s.problem.initial.time_step);
  out.first_step = out.last_step = specs.empty() ? 0 : k;
  const kernels::Executor executor(threads);
  std::vector<std::size_t> active;
  std::vector<Peer> seen;
  for (;; ++k) {
    active.clear(), seen.clear();
    bool pending = false;
    for (std::size_t i = 0; i < agents.size(); ++i) {
      if (!agents[i]->running()) continue;
      if (agents[i]->time_step() > k) {  // not there yet
        pending = true;
        continue;
      }
      active.push_back(i);
      seen.push_back(snapshot(*agents[i], specs[i], steps, scenario.dt));
    }
    if (active.empty() && !pending) break;
    out.last_step = k;
    if (on_step && !seen.empty()) on_step(AgentsStepView{k, seen, replaced});
    executor.for_blocks(active.size(), 1, [&](std::size_t b, std::size_t e) {
      std::vector<Peer> others;
      for (std::size_t n = b; n < e; ++n) {
        others.clear();
        for (std::size_t m = 0; m < active.size(); ++m)
          if (m != n) others.push_back(seen[m]);
        agents[active[n]]->step(others);
      }
    });
  }
  for (auto& a : agents) {
    out.cycles += a->result().cycles.size();
    out.results.push_back(a->take_result());
  }
  out.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace fastfrenet::planner
