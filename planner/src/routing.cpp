#include "fastfrenet/planner/routing.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <queue>
#include <unordered_map>
#include <unordered_set>

#include "fastfrenet/planner/goal.hpp"

namespace fastfrenet::planner {
namespace {

double polyline_length(const std::vector<Point2>& p) {
  double len = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) len += std::hypot(p[i].x - p[i - 1].x, p[i].y - p[i - 1].y);
  return len;
}

/// Distance from p to the lanelet's centre line and the centre line's heading there.
std::pair<double, double> centre_distance(const Lanelet& l, Point2 p) {
  double best = std::numeric_limits<double>::infinity(), heading = 0.0;
  for (std::size_t i = 1; i < l.center.size(); ++i) {
    const Point2 a = l.center[i - 1], b = l.center[i];
    const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
    const double t = len2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
    const double d = std::hypot(a.x + t * dx - p.x, a.y + t * dy - p.y);
    if (d < best) best = d, heading = std::atan2(dy, dx);
  }
  return {best, heading};
}

std::optional<ElementId> start_lanelet(const Scenario& s, const State& init, const RouteOptions& o) {
  std::vector<ElementId> candidates = lanelets_at(s, init.position);
  if (candidates.empty()) {  // slightly off the road: the nearest lanelet within max_start_distance
    double best = o.max_start_distance;
    for (const Lanelet& l : s.lanelets)
      if (const double d = centre_distance(l, init.position).first; d <= best) best = d, candidates = {l.id};
  }
  if (candidates.empty()) return std::nullopt;
  // Overlapping lanelets (junctions, opposite directions): the one heading closest to the vehicle.
  auto heading_error = [&](ElementId id) {
    const double h = centre_distance(*s.lanelet(id), init.position).second;
    return std::abs(std::remainder(h - init.orientation, 2.0 * std::numbers::pi));
  };
  return *std::min_element(candidates.begin(), candidates.end(),
                           [&](ElementId a, ElementId b) { return heading_error(a) < heading_error(b); });
}

Route make_route(const Scenario& s, std::vector<ElementId> ids, double cost) {
  Route r;
  r.cost = cost;
  auto append = [&](const Point2& p) {
    if (!r.centre_line.empty() && std::hypot(p.x - r.centre_line.back().x, p.y - r.centre_line.back().y) < 1e-6) return;
    r.centre_line.push_back(p);
  };
  auto is_lane_change = [&](ElementId from, ElementId to) {
    const Lanelet& l = *s.lanelet(from);
    return (l.adjacent_left && l.adjacent_left->id == to && l.adjacent_left->same_direction) ||
           (l.adjacent_right && l.adjacent_right->id == to && l.adjacent_right->same_direction);
  };
  // Centre lines in order. A lane change from X to its neighbour Y crosses over along the pair: X's centre line
  // up to its middle, then Y's from its middle, so the reference line has no sideways jump.
  std::size_t i = 0;
  bool from_middle = false;  // the current lanelet is entered half way by a lane change
  while (i < ids.size()) {
    const auto& c = s.lanelet(ids[i])->center;
    const bool leaves_by_change = i + 1 < ids.size() && is_lane_change(ids[i], ids[i + 1]);
    const std::size_t half = c.size() / 2;
    const std::size_t first = from_middle ? half : 0;
    const std::size_t last = leaves_by_change ? std::max<std::size_t>(1, half) - 1 : c.size() - 1;
    if (!(from_middle && leaves_by_change))  // chained lane changes: keep only the crossing
      for (std::size_t k = first; k <= last && k < c.size(); ++k) append(c[k]);
    from_middle = leaves_by_change;
    ++i;
  }
  r.lanelets = std::move(ids);
  return r;
}

}  // namespace

std::vector<ElementId> lanelets_at(const Scenario& s, Point2 p) {
  std::vector<ElementId> out;
  for (const Lanelet& l : s.lanelets)
    if (polygon_contains(lanelet_polygon(l), p)) out.push_back(l.id);
  return out;
}

std::optional<Route> shortest_route(const Scenario& s, ElementId start, std::span<const ElementId> goals,
                                    const RouteOptions& o) {
  if (!s.lanelet(start)) return std::nullopt;
  const std::unordered_set<ElementId> goal_set(goals.begin(), goals.end());
  std::unordered_map<ElementId, double> dist;
  std::unordered_map<ElementId, ElementId> prev;
  using Item = std::pair<double, ElementId>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist[start] = 0.0;
  open.push({0.0, start});
  while (!open.empty()) {
    const auto [d, id] = open.top();
    open.pop();
    if (d > dist[id]) continue;
    if (goal_set.count(id)) {
      std::vector<ElementId> ids{id};
      while (ids.back() != start) ids.push_back(prev.at(ids.back()));
      std::reverse(ids.begin(), ids.end());
      return make_route(s, std::move(ids), d);
    }
    const Lanelet& l = *s.lanelet(id);
    auto relax = [&](ElementId next, double cost) {
      const auto it = dist.find(next);
      if (it == dist.end() || d + cost < it->second) {
        dist[next] = d + cost;
        prev[next] = id;
        open.push({d + cost, next});
      }
    };
    for (ElementId n : l.successors) relax(n, polyline_length(s.lanelet(n)->center));
    if (l.adjacent_left && l.adjacent_left->same_direction) relax(l.adjacent_left->id, o.lane_change_cost);
    if (l.adjacent_right && l.adjacent_right->same_direction) relax(l.adjacent_right->id, o.lane_change_cost);
  }
  return std::nullopt;
}

std::optional<Route> plan_route(const Scenario& s, const PlanningProblem& p, const RouteOptions& o) {
  const std::optional<ElementId> start = start_lanelet(s, p.initial, o);
  if (!start) return std::nullopt;
  std::vector<ElementId> goals;
  bool positionless = p.goals.empty();
  for (const GoalState& g : p.goals) {
    goals.insert(goals.end(), g.lanelets.begin(), g.lanelets.end());
    for (const Shape& sh : g.position) {
      Point2 c = sh.center;
      if (sh.kind == Shape::Kind::polygon) {
        c = {};
        for (const Point2& v : sh.vertices) c.x += v.x / sh.vertices.size(), c.y += v.y / sh.vertices.size();
      }
      const auto under = lanelets_at(s, c);
      goals.insert(goals.end(), under.begin(), under.end());
    }
    positionless |= g.position.empty() && g.lanelets.empty();
  }
  if (!goals.empty()) {
    if (auto r = shortest_route(s, *start, goals, o)) return r;
    if (!positionless) return std::nullopt;
  }
  // No goal position: the longest chain of successors from the start (depth-first, each lanelet once).
  std::vector<ElementId> best, path{*start};
  double best_len = -1.0;
  std::unordered_set<ElementId> on_path{*start};
  std::size_t budget = 100000;  // forks make the number of chains exponential: stop after this many steps
  std::function<void(double)> dfs = [&](double len) {
    const Lanelet& l = *s.lanelet(path.back());
    if (budget == 0) return;
    --budget;
    bool extended = false;
    for (ElementId n : l.successors) {
      if (on_path.count(n)) continue;
      extended = true;
      on_path.insert(n);
      path.push_back(n);
      dfs(len + polyline_length(s.lanelet(n)->center));
      path.pop_back();
      on_path.erase(n);
    }
    if (!extended && len > best_len) best_len = len, best = path;
  };
  dfs(polyline_length(s.lanelet(*start)->center));
  return make_route(s, best, best_len);
}

}  // namespace fastfrenet::planner
