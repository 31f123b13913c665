#include "fastfrenet/simulation/goal_reaching.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "fastfrenet/scenario/goal.hpp"

namespace fastfrenet::planner {

bool goal_time_within(const PlanningProblem& problem, int k, std::size_t points) {
  const long first = static_cast<long>(k) + 1, last = static_cast<long>(k) + static_cast<long>(points) - 1;
  for (const GoalState& g : problem.goals)
    if (!g.time_step || (g.time_step->hi >= first && g.time_step->lo <= last)) return true;
  return false;
}

namespace {

double segment_distance(Point2 p, Point2 a, Point2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
  const double t = len2 > 0.0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(a.x + t * dx - p.x, a.y + t * dy - p.y);
}

/// Distance from p to a polygon's outline, 0 inside it.
double polygon_distance(std::span<const Point2> polygon, Point2 p) {
  if (polygon.empty()) return std::numeric_limits<double>::infinity();
  if (polygon_contains(polygon, p)) return 0.0;
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < polygon.size(); ++i)
    d = std::min(d, segment_distance(p, polygon[i], polygon[(i + 1) % polygon.size()]));
  return d;
}

double shape_distance(const Shape& sh, Point2 p) {
  if (sh.kind == Shape::Kind::polygon) return polygon_distance(sh.vertices, p);
  const double r = sh.kind == Shape::Kind::circle ? sh.radius : 0.5 * std::hypot(sh.length, sh.width);
  return std::max(0.0, std::hypot(p.x - sh.center.x, p.y - sh.center.y) - r);
}

/// Point j of row `row` judged at step k + i: the planned centre, the body's heading (the course less the sideslip;
/// the body follows the curvature one step late, single_track_body_headings) and speed.
bool meets_goal(const soa::PointStates& states, std::size_t row, const PlanningProblem& problem,
                const Scenario& scenario, int k, double b, std::size_t j, std::size_t i) {
  using Q = soa::PointQuantity;
  const double kappa = states.value(Q::curvature, row, j - 1);
  const double beta = std::asin(std::clamp(b * kappa, -1.0, 1.0));
  State st;
  st.time_step = k + static_cast<int>(i);
  st.position = {states.value(Q::x, row, j), states.value(Q::y, row, j)};
  st.orientation = states.value(Q::heading, row, j) - beta;
  st.velocity = states.value(Q::velocity, row, j) * std::cos(beta);
  return goal_reached(problem, scenario, st);
}

}  // namespace

PlanningProblem with_lanelet_outlines(const PlanningProblem& problem, const Scenario& scenario) {
  PlanningProblem out = problem;
  for (GoalState& g : out.goals) {
    std::vector<ElementId> unknown;  // kept: goal_reached finds no such lanelet (the goal is not met there)
    for (ElementId id : g.lanelets) {
      const Lanelet* l = scenario.lanelet(id);
      if (!l) {
        unknown.push_back(id);
        continue;
      }
      Shape outline;
      outline.kind = Shape::Kind::polygon;
      outline.vertices = lanelet_polygon(*l);
      g.position.push_back(std::move(outline));
    }
    g.lanelets = std::move(unknown);
  }
  return out;
}

double goal_distance(const PlanningProblem& problem, const Scenario& scenario, Point2 p) {
  double d = std::numeric_limits<double>::infinity();
  for (const GoalState& g : problem.goals) {
    if (g.position.empty() && g.lanelets.empty()) return 0.0;
    for (const Shape& sh : g.position) d = std::min(d, shape_distance(sh, p));
    for (ElementId id : g.lanelets)
      if (const Lanelet* l = scenario.lanelet(id)) d = std::min(d, polygon_distance(lanelet_polygon(*l), p));
  }
  return d;
}

int first_goal_point(const soa::PointStates& states, std::size_t row, const PlanningProblem& problem,
                     const Scenario& scenario, int k, double b) {
  for (std::size_t i = 1; i < states.points(); ++i)
    if (meets_goal(states, row, problem, scenario, k, b, i, i)) return static_cast<int>(i);
  return -1;
}

bool curvature_rate_only_at_start(const soa::PointStates& states, std::size_t row, double kappa_dot_max, double dt,
                                  std::size_t until) {
  // The kernel's curvature-rate test (feasibility.hpp: backward difference from point 1), on these states.
  const auto kappa = states.row(soa::PointQuantity::curvature, row);
  bool settled = false;
  for (std::size_t i = 1; i < states.points() && i <= until; ++i) {
    const bool over = std::abs(kappa[i] - kappa[i - 1]) > kappa_dot_max * dt;
    if (over && settled) return false;
    settled = settled || !over;
  }
  return true;
}

bool states_reach_goal(const soa::PointStates& states, std::size_t row, const PlanningProblem& problem,
                       const Scenario& scenario, int k, double b, int lag) {
  const std::size_t late = lag > 0 ? static_cast<std::size_t>(lag) : 0;
  bool on_time = false, lagged = late == 0;
  for (std::size_t i = 1; i < states.points() && !(on_time && lagged); ++i) {
    on_time = on_time || meets_goal(states, row, problem, scenario, k, b, i, i);
    lagged = lagged || (i > late && meets_goal(states, row, problem, scenario, k, b, i - late, i));
  }
  return on_time && lagged;
}

}  // namespace fastfrenet::planner
