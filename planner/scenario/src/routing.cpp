#include "fastfrenet/scenario/routing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <queue>
#include <unordered_map>
#include <unordered_set>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/scenario/goal.hpp"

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

/// Lanelets the initial state may be on, best first: those containing its position (or the nearest within
/// max_start_distance), ordered by how closely their heading there matches the vehicle's; lanelets heading more
/// than 90 degrees away (the opposite direction) only where nothing else is left.
std::vector<ElementId> start_lanelets(const Scenario& s, const State& init, const RouteOptions& o) {
  std::vector<ElementId> candidates = lanelets_at(s, init.position);
  if (candidates.empty()) {  // slightly off the road: the nearest lanelet within max_start_distance
    double best = o.max_start_distance;
    for (const Lanelet& l : s.lanelets)
      if (const double d = centre_distance(l, init.position).first; d <= best) best = d, candidates = {l.id};
  }
  std::vector<std::pair<double, ElementId>> by_error;
  for (ElementId id : candidates) {
    const double h = centre_distance(*s.lanelet(id), init.position).second;
    by_error.push_back({std::abs(std::remainder(h - init.orientation, 2.0 * std::numbers::pi)), id});
  }
  std::sort(by_error.begin(), by_error.end());
  std::vector<ElementId> out;
  for (const auto& [error, id] : by_error)
    if (error <= 0.5 * std::numbers::pi || out.empty()) out.push_back(id);
  return out;
}

/// Points of a polyline at increasing arc-length fractions u in [0, 1], in amortised constant time per query.
class FractionWalker {
 public:
  explicit FractionWalker(const std::vector<Point2>& p) : p_(p), total_(polyline_length(p)) {}
  Point2 at(double u) {
    const double target = u * total_;
    while (i_ + 1 < p_.size()) {
      const double seg = std::hypot(p_[i_ + 1].x - p_[i_].x, p_[i_ + 1].y - p_[i_].y);
      if (run_ + seg >= target && seg > 0.0) {
        const double t = std::clamp((target - run_) / seg, 0.0, 1.0);
        return {p_[i_].x + t * (p_[i_ + 1].x - p_[i_].x), p_[i_].y + t * (p_[i_ + 1].y - p_[i_].y)};
      }
      run_ += seg;
      ++i_;
    }
    return p_.back();
  }

 private:
  const std::vector<Point2>& p_;
  double total_;
  double run_ = 0.0;
  std::size_t i_ = 0;
};

/// The arc-length fraction (0..1) of the point of polyline `c` nearest to p.
double fraction_at(const std::vector<Point2>& c, Point2 p) {
  const double total = polyline_length(c);
  if (c.size() < 2 || !(total > 0.0)) return 0.0;
  double run = 0.0, best_run = 0.0, best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < c.size(); ++k) {
    const double dx = c[k + 1].x - c[k].x, dy = c[k + 1].y - c[k].y, seg = std::hypot(dx, dy);
    const double t = seg > 0.0 ? std::clamp(((p.x - c[k].x) * dx + (p.y - c[k].y) * dy) / (seg * seg), 0.0, 1.0) : 0.0;
    const double d = std::hypot(c[k].x + t * dx - p.x, c[k].y + t * dy - p.y);
    if (d < best) best = d, best_run = run + t * seg;
    run += seg;
  }
  return std::clamp(best_run / total, 0.0, 1.0);
}

Route make_route(const Scenario& s, std::vector<ElementId> ids, double cost, const RouteOptions& o) {
  Route r;
  r.cost = cost;
  auto& line = r.centre_line;
  auto append = [&](const Point2& p) {
    if (!line.empty() && std::hypot(p.x - line.back().x, p.y - line.back().y) < 1e-6) return;
    line.push_back(p);
  };
  // Is p behind the end of the line (against its last segment's direction)?
  auto behind = [&](const Point2& p) {
    if (line.size() < 2) return false;
    const Point2 a = line[line.size() - 2], b = line.back();
    return (p.x - b.x) * (b.x - a.x) + (p.y - b.y) * (b.y - a.y) < 0.0;
  };
  // Real maps join lanelets with small overlaps (the successor starts before its predecessor's end) and have
  // centre lines that double back for a point: the line would turn by more than 90 degrees. Points of the line's
  // tail that lie beyond the next lanelet's start (within 2 m) are dropped, and so are points behind the line's
  // end (a lanelet's last point is kept, so the line still reaches it).
  auto append_lanelet = [&](const std::vector<Point2>& c) {
    if (c.empty()) return;
    while (line.size() >= 2 && behind(c.front()) &&
           std::hypot(c.front().x - line.back().x, c.front().y - line.back().y) < 2.0)
      line.pop_back();
    for (std::size_t k = 0; k < c.size(); ++k)
      if (k + 1 == c.size() || !behind(c[k])) append(c[k]);
  };
  auto is_lane_change = [&](ElementId from, ElementId to) {
    const Lanelet& l = *s.lanelet(from);
    return (l.adjacent_left && l.adjacent_left->id == to && l.adjacent_left->same_direction) ||
           (l.adjacent_right && l.adjacent_right->id == to && l.adjacent_right->same_direction);
  };
  // Centre lines in order. A lane change (or a chain of them) from X to a neighbour Y crosses over along the whole
  // pair: X's and Y's centre lines at equal arc-length fractions u, blended with the smoothstep w(u) = 3u^2 - 2u^3,
  // so the reference line has neither a sideways jump nor a kink (w' = 0 at both ends: it leaves X and joins Y
  // tangentially; the lateral curvature is about 6 * offset / length^2).
  std::size_t i = 0;
  while (i < ids.size()) {
    std::size_t j = i;
    while (j + 1 < ids.size() && is_lane_change(ids[j], ids[j + 1])) ++j;
    const auto& from = s.lanelet(ids[i])->center;
    if (j == i) {
      append_lanelet(from);
    } else {
      const auto& to = s.lanelet(ids[j])->center;
      // About 1 m spacing, at least the lanelets' own points; capped for absurd lengths (fuzzed maps).
      const double len = std::max(polyline_length(from), polyline_length(to));
      const std::size_t n = std::max<std::size_t>(
          {from.size(), to.size(), 3, static_cast<std::size_t>(std::min(std::ceil(len), 10000.0)) + 1});
      // The crossing runs over [u0, u1] of the pair: where the route's first lanelet is left, from the start over
      // lane_change_length; every later one (a return after passing, say) along its whole pair, as when
      // lane_change_length is 0.
      const bool from_start = i == 0 && o.start && o.lane_change_length > 0.0 && len > 0.0;
      const double u0 = from_start ? fraction_at(from, *o.start) : 0.0;
      const double u1 = from_start ? std::min(1.0, u0 + std::max(o.lane_change_length, 1.0) / len) : 1.0;
      FractionWalker walk_from(from), walk_to(to);
      for (std::size_t k = 0; k < n; ++k) {
        const double u = static_cast<double>(k) / static_cast<double>(n - 1);
        const double f = u1 > u0 ? std::clamp((u - u0) / (u1 - u0), 0.0, 1.0) : 1.0, w = f * f * (3.0 - 2.0 * f);
        const Point2 a = walk_from.at(u), b = walk_to.at(u);
        append({a.x + w * (b.x - a.x), a.y + w * (b.y - a.y)});
      }
    }
    i = j + 1;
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

namespace {

/// The lanelet network as an index graph for the searches: successor edges cost the next lanelet's centre-line
/// length, lane changes to same-direction neighbours lane_change_cost (the cheaper where both connect the same
/// pair). Built once per query, so the search does no id lookups.
struct LaneletGraph {
  std::vector<ElementId> ids;
  std::unordered_map<ElementId, std::uint32_t> index;
  std::vector<std::vector<std::pair<std::uint32_t, double>>> next;

  LaneletGraph(const Scenario& s, const RouteOptions& o) {
    ids.reserve(s.lanelets.size());
    std::vector<double> length;
    for (const Lanelet& l : s.lanelets) {
      index.emplace(l.id, static_cast<std::uint32_t>(ids.size()));
      ids.push_back(l.id);
      length.push_back(polyline_length(l.center));
    }
    next.resize(ids.size());
    for (std::size_t i = 0; i < s.lanelets.size(); ++i) {
      const Lanelet& l = s.lanelets[i];
      auto add = [&](ElementId to, double cost) {
        const std::uint32_t j = index.at(to);  // the reader rejects unknown references
        for (auto& e : next[i])
          if (e.first == j) return void(e.second = std::min(e.second, cost));
        next[i].push_back({j, cost});
      };
      for (ElementId n : l.successors) add(n, length[index.at(n)]);
      if (l.adjacent_left && l.adjacent_left->same_direction) add(l.adjacent_left->id, o.lane_change_cost);
      if (l.adjacent_right && l.adjacent_right->same_direction) add(l.adjacent_right->id, o.lane_change_cost);
    }
  }
  double cost(std::uint32_t from, std::uint32_t to) const {
    for (const auto& e : next[from])
      if (e.first == to) return e.second;
    return std::numeric_limits<double>::infinity();
  }
};

struct Path {
  std::vector<std::uint32_t> nodes;  ///< graph indices
  double cost = 0.0;
};

/// Dijkstra from `start` to the first goal reached, avoiding banned lanelets and edges (indices).
std::optional<Path> dijkstra(const LaneletGraph& g, std::uint32_t start, const std::vector<char>& goal,
                             const std::vector<char>& banned,
                             const std::vector<std::pair<std::uint32_t, std::uint32_t>>& banned_edges) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> dist(g.ids.size(), kInf);
  std::vector<std::uint32_t> prev(g.ids.size(), start);
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist[start] = 0.0;
  open.push({0.0, start});
  while (!open.empty()) {
    const auto [d, u] = open.top();
    open.pop();
    if (d > dist[u]) continue;
    if (goal[u]) {
      Path p{{u}, d};
      while (p.nodes.back() != start) p.nodes.push_back(prev[p.nodes.back()]);
      std::reverse(p.nodes.begin(), p.nodes.end());
      return p;
    }
    for (const auto& [v, cost] : g.next[u]) {
      if (banned[v] || d + cost >= dist[v]) continue;
      if (std::find(banned_edges.begin(), banned_edges.end(), std::pair{u, v}) != banned_edges.end()) continue;
      dist[v] = d + cost;
      prev[v] = u;
      open.push({d + cost, v});
    }
  }
  return std::nullopt;
}

/// Direction of a lanelet's centre line at its segment nearest to p.
double lanelet_heading_at(const Lanelet& l, Point2 p) {
  double best = std::numeric_limits<double>::infinity(), heading = 0.0;
  for (std::size_t i = 0; i + 1 < l.center.size(); ++i) {
    const Point2 a = l.center[i], b = l.center[i + 1];
    const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
    if (len2 <= 0.0) continue;
    const double t = std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0);
    const double d = std::hypot(a.x + t * dx - p.x, a.y + t * dy - p.y);
    if (d < best) best = d, heading = std::atan2(dy, dx);
  }
  return heading;
}

/// Lanelets a planning problem's goals name or cover; `positionless` is set when some goal has no position. Where
/// a goal's shape lies on several lanelets (a junction: the straight lane and the turn overlap), those running in
/// the goal's orientation interval (within kGoalHeadingTolerance) are taken, all of them where none does.
std::vector<ElementId> goal_lanelets(const Scenario& s, const PlanningProblem& p, bool& positionless) {
  constexpr double kGoalHeadingTolerance = 0.35;  // rad: recorded goals are often taken mid-lane-change
  std::vector<ElementId> goals;
  positionless = p.goals.empty();
  for (const GoalState& g : p.goals) {
    goals.insert(goals.end(), g.lanelets.begin(), g.lanelets.end());
    for (const Shape& sh : g.position) {
      const Point2 c = sh.centre();
      std::vector<ElementId> under = lanelets_at(s, c);
      if (g.orientation && under.size() > 1) {
        const Interval wide{g.orientation->lo - kGoalHeadingTolerance, g.orientation->hi + kGoalHeadingTolerance};
        std::vector<ElementId> aligned;
        for (ElementId id : under)
          if (angle_interval_contains(wide, lanelet_heading_at(*s.lanelet(id), c))) aligned.push_back(id);
        if (!aligned.empty()) under = std::move(aligned);
      }
      goals.insert(goals.end(), under.begin(), under.end());
    }
    positionless |= g.position.empty() && g.lanelets.empty();
  }
  return goals;
}

/// The longest chain of successors from `start` (depth-first, each lanelet once).
Route longest_continuation(const Scenario& s, ElementId start) {
  std::vector<ElementId> best, path{start};
  double best_len = -1.0;
  std::unordered_set<ElementId> on_path{start};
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
  dfs(polyline_length(s.lanelet(start)->center));
  return make_route(s, best, best_len, {});
}

}  // namespace

std::optional<Route> shortest_route(const Scenario& s, ElementId start, std::span<const ElementId> goals,
                                    const RouteOptions& o) {
  auto routes = shortest_routes(s, start, goals, 1, o);
  if (routes.empty()) return std::nullopt;
  return std::move(routes.front());
}

std::vector<Route> shortest_routes(const Scenario& s, ElementId start, std::span<const ElementId> goals,
                                   std::size_t k, const RouteOptions& o) {
  if (k == 0) throw InvalidInput("shortest_routes: k must be at least 1");
  std::vector<Route> out;
  const LaneletGraph g(s, o);
  const auto start_it = g.index.find(start);
  if (start_it == g.index.end()) return out;
  std::vector<char> goal(g.ids.size(), 0), banned(g.ids.size(), 0);
  for (ElementId id : goals)
    if (const auto it = g.index.find(id); it != g.index.end()) goal[it->second] = 1;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> banned_edges;
  auto id_order = [&](const Path& a, const Path& b) {  // ties: a stable choice, ordered by lanelet ids
    return std::lexicographical_compare(a.nodes.begin(), a.nodes.end(), b.nodes.begin(), b.nodes.end(),
                                        [&](std::uint32_t x, std::uint32_t y) { return g.ids[x] < g.ids[y]; });
  };
  // Yen's algorithm: each further route leaves an accepted one at a "spur" lanelet, along an edge no accepted
  // route with the same root takes, and avoids the root's lanelets (loopless).
  std::vector<Path> accepted, candidates;
  if (auto first = dijkstra(g, start_it->second, goal, banned, banned_edges)) accepted.push_back(std::move(*first));
  while (!accepted.empty() && accepted.size() < k) {
    const Path last = accepted.back();
    double root_cost = 0.0;
    for (std::size_t i = 0; i + 1 < last.nodes.size(); ++i) {
      const auto root_end = last.nodes.begin() + static_cast<std::ptrdiff_t>(i) + 1;
      banned_edges.clear();
      for (const Path& a : accepted)
        if (a.nodes.size() > i + 1 && std::equal(last.nodes.begin(), root_end, a.nodes.begin()))
          banned_edges.push_back({a.nodes[i], a.nodes[i + 1]});
      for (auto it = last.nodes.begin(); it + 1 != root_end; ++it) banned[*it] = 1;
      if (auto spur = dijkstra(g, last.nodes[i], goal, banned, banned_edges)) {
        Path p{{last.nodes.begin(), root_end - 1}, root_cost + spur->cost};
        p.nodes.insert(p.nodes.end(), spur->nodes.begin(), spur->nodes.end());
        const auto same = [&](const Path& q) { return q.nodes == p.nodes; };
        if (std::none_of(candidates.begin(), candidates.end(), same) &&
            std::none_of(accepted.begin(), accepted.end(), same))
          candidates.push_back(std::move(p));
      }
      for (auto it = last.nodes.begin(); it + 1 != root_end; ++it) banned[*it] = 0;
      root_cost += g.cost(last.nodes[i], last.nodes[i + 1]);
    }
    if (candidates.empty()) break;
    const auto best = std::min_element(candidates.begin(), candidates.end(), [&](const Path& a, const Path& b) {
      return a.cost < b.cost || (a.cost == b.cost && id_order(a, b));
    });
    accepted.push_back(std::move(*best));
    candidates.erase(best);
  }
  for (const Path& p : accepted) {
    std::vector<ElementId> ids;
    for (std::uint32_t n : p.nodes) ids.push_back(g.ids[n]);
    out.push_back(make_route(s, std::move(ids), p.cost, o));
  }
  return out;
}

std::optional<Route> plan_route(const Scenario& s, const PlanningProblem& p, const RouteOptions& o) {
  auto routes = candidate_routes(s, p, 1, o);
  if (routes.empty()) return std::nullopt;
  return std::move(routes.front());
}

std::vector<Route> candidate_routes(const Scenario& s, const PlanningProblem& p, std::size_t k,
                                    const RouteOptions& options) {
  if (k == 0) throw InvalidInput("candidate_routes: k must be at least 1");
  RouteOptions o = options;
  if (!o.start) o.start = p.initial.position;
  const std::vector<ElementId> starts = start_lanelets(s, p.initial, o);
  if (starts.empty()) return {};
  bool positionless = false;
  const std::vector<ElementId> goals = goal_lanelets(s, p, positionless);
  if (!goals.empty()) {
    // In a junction several lanelets overlap the start: the best-heading one from which a goal is reachable.
    for (ElementId start : starts)
      if (auto routes = shortest_routes(s, start, goals, k, o); !routes.empty()) return routes;
    if (!positionless) return {};
  }
  return {longest_continuation(s, starts.front())};
}

}  // namespace fastfrenet::planner
