#include "fastfrenet/simulation/closed_loop.hpp"

#include <cmath>

#include "fastfrenet/motion/vehicle.hpp"
#include "closed_loop_agent.hpp"

namespace fastfrenet::planner {

std::string_view status_name(AgentStatus s) noexcept {
  switch (s) {
    case AgentStatus::running: return "running";
    case AgentStatus::goal_reached: return "goal_reached";
    case AgentStatus::goal_reached_faster: return "goal_reached_faster";
    case AgentStatus::goal_reached_out_of_time: return "goal_reached_out_of_time";
    case AgentStatus::missed_target: return "missed_target";
    case AgentStatus::time_limit: return "time_limit";
    case AgentStatus::collision: return "collision";
    case AgentStatus::off_road: return "off_road";
    case AgentStatus::error: return "error";
  }
  return "?";
}

PlannerConfig PlannerConfig::defaults() {
  PlannerConfig c;
  c.funnel.least_infeasible_fallback = true;  // users of the peer ask for it; the cycle records the outcome
  // 1 m of stopping margin before obstacles (docs/evaluation.md: 21 -> 15 collisions on the shared set, the same goals)
  c.funnel.collision_margin = 1.0;
  c.backend = {kernels::Precision::float32, kernels::best_isa()};
  // A lateral move below the low-velocity threshold spreads over 10 m at least: the quintic that takes a heading
  // offset of 0.15 rad back to the lane has d_sss ~ 36 * 0.15 / u1^2, and v d_sss stays within the curvature-rate
  // limit (0.155 1/(m s), vehicle type 2) up to 2 m/s only from u1 ~ 8.3 m on.
  c.sampling.low_velocity_min_arc_length = 10.0;
  c.sampling.low_velocity_end_in_arc_length = true;  // stopping trajectories: no curvature singularity at the stop
  c.sampling.a_max = c.vehicle.a_max;
  c.sampling.v_max = c.vehicle.v_max;
  c.evaluation.grid.dt = c.sampling.dt;
  c.evaluation.grid.points = static_cast<std::size_t>(std::lround(c.sampling.horizon / c.sampling.dt)) + 1;
  c.evaluation.limits = kinematic_limits(c.vehicle);
  using soa::CostTerm;
  c.evaluation.weights[CostTerm::lateral_jerk] = 0.2;
  c.evaluation.weights[CostTerm::longitudinal_jerk] = 0.2;
  c.evaluation.weights[CostTerm::distance_to_reference] = 5.0;
  c.evaluation.weights[CostTerm::velocity_offset] = 1.0;
  c.evaluation.weights[CostTerm::collision_probability] = 0.2;
  c.funnel.ego_half_length = 0.5 * c.vehicle.length;
  c.funnel.ego_half_width = 0.5 * c.vehicle.width;
  return c;
}

SimulationResult simulate(const Scenario& scenario, const PlanningProblem& problem, const PlannerConfig& config,
                          const CycleObserver& on_cycle) {
  ClosedLoopAgent agent(scenario, problem, config);
  while (agent.running()) agent.step({}, on_cycle);
  return agent.take_result();
}

}  // namespace fastfrenet::planner
