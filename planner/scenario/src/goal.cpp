#include "fastfrenet/scenario/goal.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace fastfrenet::planner {
namespace {

double wrap(double a) {  // into [-pi, pi), as commonroad-io's make_valid_orientation_interval helpers do
  constexpr double two_pi = 2.0 * std::numbers::pi;
  return a - two_pi * std::floor((a + std::numbers::pi) / two_pi);
}

bool on_segment(Point2 a, Point2 b, Point2 p) {
  const double cross = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
  const double scale = std::max({std::abs(b.x - a.x), std::abs(b.y - a.y), 1.0});
  if (std::abs(cross) > 1e-12 * scale * scale) return false;
  return p.x >= std::min(a.x, b.x) - 1e-12 && p.x <= std::max(a.x, b.x) + 1e-12 &&
         p.y >= std::min(a.y, b.y) - 1e-12 && p.y <= std::max(a.y, b.y) + 1e-12;
}

}  // namespace

bool angle_interval_contains(const Interval& iv, double angle) noexcept {
  const double x = wrap(angle - iv.lo);
  return x >= 0.0 && x <= wrap(iv.hi - iv.lo);
}

bool polygon_contains(std::span<const Point2> poly, Point2 p) noexcept {
  const std::size_t n = poly.size();
  if (n < 3) return false;
  bool inside = false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    if (on_segment(poly[j], poly[i], p)) return true;
    if ((poly[i].y > p.y) != (poly[j].y > p.y)) {
      const double x = poly[j].x + (p.y - poly[j].y) * (poly[i].x - poly[j].x) / (poly[i].y - poly[j].y);
      if (p.x < x) inside = !inside;
    }
  }
  return inside;
}

bool shape_contains(const Shape& s, Point2 p) noexcept {
  switch (s.kind) {
    case Shape::Kind::rectangle: {
      const double c = std::cos(s.orientation), sn = std::sin(s.orientation);
      const double dx = p.x - s.center.x, dy = p.y - s.center.y;
      const double lx = c * dx + sn * dy, ly = -sn * dx + c * dy;
      const double eps = 1e-12 * std::max({1.0, s.length, s.width});
      return std::abs(lx) <= 0.5 * s.length + eps && std::abs(ly) <= 0.5 * s.width + eps;
    }
    case Shape::Kind::circle:
      return std::hypot(p.x - s.center.x, p.y - s.center.y) <= s.radius;
    case Shape::Kind::polygon:
      return polygon_contains(s.vertices, p);
  }
  return false;
}

std::vector<Point2> lanelet_polygon(const Lanelet& l) {
  std::vector<Point2> poly(l.right.begin(), l.right.end());
  poly.insert(poly.end(), l.left.rbegin(), l.left.rend());
  return poly;
}

bool goal_state_reached(const GoalState& g, const Scenario& scenario, const State& st) {
  if (g.time_step && !g.time_step->contains(st.time_step)) return false;
  if (g.velocity && !g.velocity->contains(st.velocity)) return false;
  if (g.orientation && !angle_interval_contains(*g.orientation, st.orientation)) return false;
  if (g.position.empty() && g.lanelets.empty()) return true;
  for (const Shape& s : g.position)
    if (shape_contains(s, st.position)) return true;
  for (ElementId id : g.lanelets)
    if (const Lanelet* l = scenario.lanelet(id); l && polygon_contains(lanelet_polygon(*l), st.position)) return true;
  return false;
}

bool goal_reached(const PlanningProblem& p, const Scenario& scenario, const State& st) {
  for (const GoalState& g : p.goals)
    if (goal_state_reached(g, scenario, st)) return true;
  return false;
}

namespace {

/// Points of a shape to test against the lanelets: centre first, then outline, then an interior grid.
std::vector<Point2> shape_samples(const Shape& sh) {
  std::vector<Point2> pts{sh.centre()};
  auto grid = [&](double hl, double hw, double orientation, Point2 c) {
    const double co = std::cos(orientation), si = std::sin(orientation);
    const int nu = static_cast<int>(std::ceil(2.0 * hl / 0.5)), nw = static_cast<int>(std::ceil(2.0 * hw / 0.5));
    for (int i = 0; i <= nu; ++i)
      for (int j = 0; j <= nw; ++j) {
        const double u = -hl + 2.0 * hl * i / std::max(nu, 1), w = -hw + 2.0 * hw * j / std::max(nw, 1);
        pts.push_back({c.x + co * u - si * w, c.y + si * u + co * w});
      }
  };
  switch (sh.kind) {
    case Shape::Kind::rectangle: grid(0.5 * sh.length, 0.5 * sh.width, sh.orientation, sh.center); break;
    case Shape::Kind::circle: {
      grid(sh.radius, sh.radius, 0.0, sh.center);
      std::erase_if(pts, [&](Point2 p) { return std::hypot(p.x - sh.center.x, p.y - sh.center.y) > sh.radius; });
      pts.insert(pts.begin(), sh.center);
      for (int i = 0; i < 16; ++i) {  // the outline
        const double a = std::numbers::pi * i / 8.0;
        pts.push_back({sh.center.x + sh.radius * std::cos(a), sh.center.y + sh.radius * std::sin(a)});
      }
      break;
    }
    case Shape::Kind::polygon: {
      if (sh.vertices.empty()) break;
      pts.insert(pts.end(), sh.vertices.begin(), sh.vertices.end());
      double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
      for (const Point2& v : sh.vertices) x0 = std::min(x0, v.x), x1 = std::max(x1, v.x), y0 = std::min(y0, v.y), y1 = std::max(y1, v.y);
      std::vector<Point2> box;
      std::swap(box, pts);
      grid(0.5 * (x1 - x0), 0.5 * (y1 - y0), 0.0, {0.5 * (x0 + x1), 0.5 * (y0 + y1)});
      std::erase_if(pts, [&](Point2 p) { return !polygon_contains(sh.vertices, p); });
      box.insert(box.end(), pts.begin(), pts.end());
      pts = std::move(box);
      break;
    }
  }
  return pts;
}

}  // namespace

std::optional<std::string> unreachable_goal(const PlanningProblem& p, double v_max) {
  if (p.goals.empty()) return "the planning problem has no goal state (nothing can be reached)";
  std::string reasons;
  const auto number = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  for (std::size_t i = 0; i < p.goals.size(); ++i) {
    const GoalState& g = p.goals[i];
    std::string why;
    if (g.time_step && g.time_step->hi < static_cast<double>(p.initial.time_step))
      why = "its time interval [" + number(g.time_step->lo) + ", " + number(g.time_step->hi) +
            "] ends before the initial time step " + std::to_string(p.initial.time_step);
    else if (g.velocity && g.velocity->lo > v_max)
      why = "its velocity interval [" + number(g.velocity->lo) + ", " + number(g.velocity->hi) +
            "] m/s lies above the vehicle's top speed " + number(v_max) + " m/s";
    else if (g.velocity && g.velocity->hi < 0.0)
      why = "its velocity interval [" + number(g.velocity->lo) + ", " + number(g.velocity->hi) + "] m/s lies below 0";
    if (why.empty()) return std::nullopt;  // this goal may be met
    reasons += (reasons.empty() ? "" : "; ") + ("goal " + std::to_string(i + 1) + ": ") + why;
  }
  return "no goal state can be met: " + reasons;
}

bool goal_on_road(const PlanningProblem& p, const Scenario& scenario) {
  if (p.goals.empty()) return true;
  std::vector<std::vector<Point2>> polygons;
  for (const Lanelet& l : scenario.lanelets) polygons.push_back(lanelet_polygon(l));
  for (const GoalState& g : p.goals) {
    if (g.position.empty() || !g.lanelets.empty()) return true;  // no position, or lanelets (on the road)
    for (const Shape& sh : g.position)
      for (const Point2& q : shape_samples(sh))
        for (const auto& poly : polygons)
          if (polygon_contains(poly, q)) return true;
  }
  return false;
}

}  // namespace fastfrenet::planner
