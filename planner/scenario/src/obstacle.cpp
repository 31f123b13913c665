// Obstacle lifetime, states and occupied regions over time (commonroad-io semantics: see scenario.hpp).

#include <algorithm>
#include <cmath>

#include "fastfrenet/scenario/scenario.hpp"

namespace fastfrenet::planner {
namespace {

bool exists_forever(const Obstacle& o) noexcept {
  return o.role == Obstacle::Role::static_obstacle || o.role == Obstacle::Role::environment;
}

/// Radius of the smallest origin-centred circle that contains the shape (obstacle frame).
double circumradius(const Shape& sh) noexcept {
  switch (sh.kind) {
    case Shape::Kind::circle: return std::hypot(sh.center.x, sh.center.y) + sh.radius;
    case Shape::Kind::rectangle:
      return std::hypot(sh.center.x, sh.center.y) + 0.5 * std::hypot(sh.length, sh.width);
    case Shape::Kind::polygon: {
      double r = 0.0;
      for (const Point2& v : sh.vertices) r = std::max(r, std::hypot(v.x, v.y));
      return r;
    }
  }
  return 0.0;
}

/// A circle (world frame) that contains the region shape.
Shape enclosing_circle(const Shape& region) {
  Shape c;
  c.kind = Shape::Kind::circle;
  c.center = region.centre();
  Shape centred = region;  // the region moved so that its centre is the origin
  centred.center = {};
  for (Point2& v : centred.vertices) v = {v.x - c.center.x, v.y - c.center.y};
  c.radius = circumradius(centred);
  return c;
}

/// The obstacle-frame shape placed at a pose.
Shape placed(const Shape& sh, Point2 p, double heading) {
  const double c = std::cos(heading), s = std::sin(heading);
  auto to_world = [&](Point2 q) { return Point2{p.x + c * q.x - s * q.y, p.y + s * q.x + c * q.y}; };
  Shape w = sh;
  w.center = to_world(sh.center);
  w.orientation = sh.orientation + heading;
  for (Point2& v : w.vertices) v = to_world(v);
  return w;
}

}  // namespace

int Obstacle::first_step() const noexcept { return initial ? initial->time_step : 0; }

std::optional<int> Obstacle::last_step() const noexcept {
  if (exists_forever(*this)) return std::nullopt;
  int last = first_step();
  if (!trajectory.empty()) last = std::max(last, trajectory.back().time_step);
  for (const Occupancy& oc : occupancies) last = std::max(last, static_cast<int>(oc.time.hi));
  return last;
}

bool Obstacle::exists_at(int step) const noexcept {
  if (exists_forever(*this)) return true;
  const auto last = last_step();
  return step >= first_step() && step <= *last;
}

std::optional<State> Obstacle::state_at(int step) const {
  if (!exists_at(step)) return std::nullopt;
  if (initial && (exists_forever(*this) || step == initial->time_step)) return initial;
  // Trajectory steps are consecutive in conforming files: try the direct index before searching.
  const std::size_t k = static_cast<std::size_t>(step - first_step() - 1);
  if (k < trajectory.size() && trajectory[k].time_step == step) return trajectory[k];
  const auto it = std::find_if(trajectory.begin(), trajectory.end(), [&](const State& s) { return s.time_step == step; });
  if (it == trajectory.end()) return std::nullopt;
  return *it;
}

std::vector<Shape> Obstacle::occupancy_at(int step) const {
  std::vector<Shape> out;
  if (!exists_at(step)) return out;
  for (const Occupancy& oc : occupancies)
    if (oc.time.contains(step)) out.insert(out.end(), oc.shape.begin(), oc.shape.end());
  if (!out.empty()) return out;
  if (!initial && occupancies.empty()) return shape;  // environment obstacles: the shape is in the world frame
  const std::optional<State> st = state_at(step);
  if (!st) return out;
  if (st->position_region.empty()) {
    for (const Shape& sh : shape) out.push_back(placed(sh, st->position, st->orientation));
    return out;
  }
  double body = 0.0;
  for (const Shape& sh : shape) body = std::max(body, circumradius(sh));
  for (const Shape& region : st->position_region) {
    Shape c = enclosing_circle(region);
    c.radius += body;
    out.push_back(c);
  }
  return out;
}

}  // namespace fastfrenet::planner
