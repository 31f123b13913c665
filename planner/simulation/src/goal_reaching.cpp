#include "fastfrenet/simulation/goal_reaching.hpp"

#include <algorithm>
#include <cmath>

#include "fastfrenet/scenario/goal.hpp"

namespace fastfrenet::planner {

bool goal_time_within(const PlanningProblem& problem, int k, std::size_t points) {
  const long first = static_cast<long>(k) + 1, last = static_cast<long>(k) + static_cast<long>(points) - 1;
  for (const GoalState& g : problem.goals)
    if (!g.time_step || (g.time_step->hi >= first && g.time_step->lo <= last)) return true;
  return false;
}

bool states_reach_goal(const soa::PointStates& states, std::size_t row, const PlanningProblem& problem,
                       const Scenario& scenario, int k, double b, int late_margin) {
  using Q = soa::PointQuantity;
  const auto x = states.row(Q::x, row), y = states.row(Q::y, row), heading = states.row(Q::heading, row);
  const auto v = states.row(Q::velocity, row), kappa = states.row(Q::curvature, row);
  State st;
  for (std::size_t i = 1; i < states.points(); ++i) {
    st.time_step = k + static_cast<int>(i);
    // The body follows the curvature one step late (single_track_body_headings).
    const double beta = std::asin(std::clamp(b * kappa[i - 1], -1.0, 1.0));
    st.position = {x[i], y[i]};
    st.orientation = heading[i] - beta;
    st.velocity = v[i] * std::cos(beta);
    if (!goal_reached(problem, scenario, st)) continue;
    if (late_margin == 0) return true;
    st.time_step += late_margin;
    if (goal_reached(problem, scenario, st)) return true;
  }
  return false;
}

}  // namespace fastfrenet::planner
