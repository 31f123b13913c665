#include "fastfrenet/behavior/occlusion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "fastfrenet/frame/geometry.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/scenario/routing.hpp"

namespace fastfrenet::planner {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double cross(Point2 a, Point2 b) { return a.x * b.y - a.y * b.x; }
double distance(Point2 a, Point2 b) { return std::hypot(a.x - b.x, a.y - b.y); }
Point2 minus(Point2 a, Point2 b) { return {a.x - b.x, a.y - b.y}; }
Point2 lerp(Point2 a, Point2 b, double u) { return {a.x + u * (b.x - a.x), a.y + u * (b.y - a.y)}; }
double wrap(double a) { return a - kTwoPi * std::floor(a / kTwoPi); }  // [0, 2 pi)

/// The outline of a world-frame shape (rectangle corners, a 12-gon for a circle, a polygon's vertices).
std::vector<Point2> outline(const Shape& s) {
  std::vector<Point2> out;
  if (s.kind == Shape::Kind::rectangle) {
    const double c = std::cos(s.orientation), n = std::sin(s.orientation), l = 0.5 * s.length, w = 0.5 * s.width;
    for (const auto& [a, b] : {std::pair{l, w}, {-l, w}, {-l, -w}, {l, -w}})
      out.push_back({s.center.x + c * a - n * b, s.center.y + n * a + c * b});
  } else if (s.kind == Shape::Kind::circle) {
    for (int i = 0; i < 12; ++i)
      out.push_back({s.center.x + s.radius * std::cos(kTwoPi * i / 12), s.center.y + s.radius * std::sin(kTwoPi * i / 12)});
  } else {
    out = s.vertices;
  }
  return out;
}

/// A polyline walked by arc length: the point and direction at distance u from its start (beyond the end: on
/// along the last segment).
struct Polyline {
  std::vector<Point2> p;
  std::vector<double> s;  ///< arc length at each point
  explicit Polyline(std::vector<Point2> points) : p(std::move(points)) {
    s.assign(p.size(), 0.0);
    for (std::size_t i = 1; i < p.size(); ++i) s[i] = s[i - 1] + distance(p[i - 1], p[i]);
  }
  void at(double u, Point2& out, double& heading) const {
    std::size_t i = 1;
    while (i + 1 < p.size() && s[i] < u) ++i;
    const double len = s[i] - s[i - 1];
    const double f = len > 0.0 ? (u - s[i - 1]) / len : 0.0;  // > 1 beyond the end
    out = {p[i - 1].x + f * (p[i].x - p[i - 1].x), p[i - 1].y + f * (p[i].y - p[i - 1].y)};
    heading = std::atan2(p[i].y - p[i - 1].y, p[i].x - p[i - 1].x);
  }
};

PredictedObstacle phantom_record(ElementId id, const std::string& type, double length, double width) {
  PredictedObstacle o;
  o.id = id, o.type = type, o.length = length, o.width = width;
  type_properties(type, o.mass, o.vulnerable);
  return o;
}

bool contains(std::span<const ElementId> ids, ElementId id) { return std::find(ids.begin(), ids.end(), id) != ids.end(); }

/// Where a pedestrian may stand: off every lanelet, or on a sidewalk or crosswalk lanelet.
bool pedestrian_ground(const Scenario& scenario, Point2 p) {
  for (ElementId id : lanelets_at(scenario, p)) {
    const Lanelet* l = scenario.lanelet(id);
    if (!l || std::none_of(l->types.begin(), l->types.end(), [](const std::string& t) {
          return t == "sidewalk" || t == "crosswalk";
        }))
      return false;
  }
  return true;
}

/// Walks upstream from `from` (a point on lanelet l's centre line, after vertex `seg`) through l and its first
/// predecessors off the route, at most `lookback` m; returns the polyline from the first point that cannot be
/// seen to `from` (empty when every sampled point is visible).
std::vector<Point2> hidden_approach(const Scenario& scenario, const Lanelet* l, std::size_t seg, Point2 from,
                                    std::span<const ElementId> route, const VisibleArea& visible,
                                    const OcclusionSettings& st) {
  std::vector<Point2> back{from};  // from the conflict upstream
  double walked = 0.0, next_sample = st.spacing;
  Point2 at = from;
  while (l && walked < st.vehicle_lookback) {
    for (std::size_t i = seg + 1; i-- > 0 && walked < st.vehicle_lookback;) {
      const Point2 q = l->center[i];
      const double len = distance(at, q);
      while (next_sample <= walked + len && next_sample <= st.vehicle_lookback) {
        const Point2 c = lerp(at, q, len > 0.0 ? (next_sample - walked) / len : 0.0);
        if (!visible.visible(c) && !visible.inside_blocker(c)) {
          back.push_back(c);
          return {back.rbegin(), back.rend()};
        }
        next_sample += st.spacing;
      }
      walked += len, at = q;
      back.push_back(q);
    }
    const Lanelet* prev = nullptr;
    for (ElementId id : l->predecessors)
      if (!contains(route, id) && (prev = scenario.lanelet(id))) break;
    l = prev;
    if (l) seg = l->center.size() >= 2 ? l->center.size() - 2 : 0;
  }
  return {};
}

}  // namespace

void validate(const OcclusionSettings& s) {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw InvalidInput(std::string("occlusion: ") + what);
  };
  need(std::isfinite(s.sensor_range) && s.sensor_range > 0.0, "sensor_range must be > 0");
  need(s.rays >= 8 && s.rays <= 100000, "rays must be in 8..100000");
  need(std::isfinite(s.lookahead) && s.lookahead > 0.0, "lookahead must be > 0");
  need(std::isfinite(s.spacing) && s.spacing > 0.05, "spacing must be > 0.05 m");
  need(std::isfinite(s.pedestrian_min_offset) && s.pedestrian_min_offset >= 0.0 &&
           std::isfinite(s.pedestrian_max_offset) && s.pedestrian_max_offset >= s.pedestrian_min_offset,
       "pedestrian offsets must satisfy 0 <= min <= max");
  need(std::isfinite(s.pedestrian_speed) && s.pedestrian_speed > 0.0, "pedestrian_speed must be > 0");
  need(std::isfinite(s.vehicle_lookback) && s.vehicle_lookback > 0.0, "vehicle_lookback must be > 0");
  need(std::isfinite(s.vehicle_speed) && s.vehicle_speed > 0.0, "vehicle_speed must be > 0");
  need(std::isfinite(s.deceleration) && s.deceleration > 0.0, "deceleration must be > 0");
  need(std::isfinite(s.margin) && s.margin >= 0.0, "margin must be >= 0");
}

VisibleArea::VisibleArea(Point2 origin, std::span<const std::vector<Point2>> blockers, double range, int rays)
    : origin_(origin), range_(range), free_(static_cast<std::size_t>(std::max(rays, 8)), range) {
  const auto n = free_.size();
  const double step = kTwoPi / static_cast<double>(n);
  for (const auto& poly : blockers) {
    if (poly.size() < 2 || (poly.size() >= 3 && point_in_polygon(origin, poly))) continue;
    blockers_.push_back(poly);
    for (std::size_t e = 0; e < poly.size(); ++e) {
      const Point2 a = minus(poly[e], origin), b = minus(poly[(e + 1) % poly.size()], origin);
      if (std::hypot(a.x, a.y) > range + distance(poly[e], poly[(e + 1) % poly.size()])) continue;  // beyond range
      // The rays between the edge's two end angles (the shorter way round: the origin is not on the edge).
      const double ta = std::atan2(a.y, a.x), tb = std::atan2(b.y, b.x);
      const double d = std::remainder(tb - ta, kTwoPi);
      const double start = wrap(d >= 0.0 ? ta : tb);
      const auto first = static_cast<long>(std::ceil(start / step));
      const auto last = static_cast<long>(std::floor((start + std::abs(d)) / step));
      const Point2 ab = minus(b, a);
      for (long i = first; i <= last; ++i) {
        const double th = static_cast<double>(i) * step;
        const Point2 dir{std::cos(th), std::sin(th)};
        const double den = cross(dir, ab);
        if (std::abs(den) < 1e-12) continue;
        const double t = cross(a, ab) / den, u = cross(a, dir) / den;
        if (t >= 0.0 && u >= -1e-9 && u <= 1.0 + 1e-9) {
          double& f = free_[static_cast<std::size_t>(i) % n];
          f = std::min(f, t);
        }
      }
    }
  }
}

bool VisibleArea::in_range(Point2 p) const noexcept { return distance(p, origin_) <= range_; }

bool VisibleArea::visible(Point2 p) const noexcept {
  const double r = distance(p, origin_);
  if (r > range_) return false;
  const auto n = free_.size();
  const double f = wrap(std::atan2(p.y - origin_.y, p.x - origin_.x)) / (kTwoPi / static_cast<double>(n));
  const auto i0 = static_cast<std::size_t>(std::floor(f)) % n;
  return r <= std::min(free_[i0], free_[(i0 + 1) % n]);
}

bool VisibleArea::inside_blocker(Point2 p) const noexcept {
  return std::any_of(blockers_.begin(), blockers_.end(),
                     [&](const std::vector<Point2>& b) { return b.size() >= 3 && point_in_polygon(p, b); });
}

std::vector<Point2> VisibleArea::outline() const {
  std::vector<Point2> out;
  const double step = kTwoPi / static_cast<double>(free_.size());
  for (std::size_t i = 0; i < free_.size(); ++i)
    out.push_back({origin_.x + free_[i] * std::cos(step * i), origin_.y + free_[i] * std::sin(step * i)});
  return out;
}

std::vector<std::vector<Point2>> view_blockers(const Scenario& scenario, int k, std::span<const ElementId> skip,
                                               std::span<const Peer> peers) {
  std::vector<std::vector<Point2>> out;
  for (const Obstacle& o : scenario.obstacles) {
    if (contains(skip, o.id)) continue;
    for (const Shape& s : o.occupancy_at(k)) out.push_back(outline(s));
  }
  for (const Peer& p : peers) {
    Shape box;
    box.kind = Shape::Kind::rectangle;
    box.length = p.prediction.length, box.width = p.prediction.width;
    box.center = p.now.position, box.orientation = p.now.orientation;
    out.push_back(outline(box));
  }
  return out;
}

std::vector<Phantom> phantom_road_users(const Scenario& scenario, const CurvilinearFrame& frame,
                                        std::span<const ElementId> route, const kernels::FrenetState& ego,
                                        const VisibleArea& visible, const OcclusionSettings& st, std::size_t steps,
                                        double dt, const UncertaintyModel& u) {
  validate(st);
  std::vector<Phantom> out;
  const double s_end = std::min(ego.s + st.lookahead, frame.s_max());
  auto next_id = [&] { return kPhantomIdBase + static_cast<ElementId>(out.size()); };
  // Pedestrians: the nearest hidden point beside the lane on each side, walking across the path.
  if (st.pedestrians)
    for (const double side : {1.0, -1.0}) {
      bool found = false;
      for (double s = ego.s + st.spacing; s <= s_end && !found; s += st.spacing)
        for (double d = st.pedestrian_min_offset; d <= st.pedestrian_max_offset + 1e-9 && !found; d += st.spacing) {
          const Point2 p = frame.to_cartesian(s, side * d);
          if (!visible.in_range(p) || visible.visible(p) || visible.inside_blocker(p) || !pedestrian_ground(scenario, p))
            continue;
          found = true;
          Phantom ph;
          ph.prediction = phantom_record(next_id(), "pedestrian", 0.8, 0.8);
          ph.conflict_s = s, ph.distance = d, ph.speed = st.pedestrian_speed;
          const Point2 centre = frame.to_cartesian(s, 0.0);
          const double heading = std::atan2(centre.y - p.y, centre.x - p.x);
          for (std::size_t i = 0; i < steps; ++i) {
            const double t = static_cast<double>(i) * dt;
            PredictedState ps;
            // Across the path to the other side's farthest offset, then standing there.
            ps.position = frame.to_cartesian(s, side * std::max(d - st.pedestrian_speed * t, -st.pedestrian_max_offset));
            ps.orientation = heading;
            grown_covariance(ps, t, u);
            ph.prediction.states.push_back(ps);
          }
          out.push_back(std::move(ph));
        }
    }
  if (!st.vehicles) return out;
  // Vehicles: per lanelet that crosses the route ahead or merges into it, the hidden approach to the conflict.
  const double reach = st.lookahead + st.vehicle_lookback + 10.0;
  const Point2 here = visible.origin();
  std::vector<Projection> proj;
  for (const Lanelet& l : scenario.lanelets) {
    if (l.center.size() < 2 || contains(route, l.id)) continue;
    if (std::any_of(l.predecessors.begin(), l.predecessors.end(), [&](ElementId p) { return contains(route, p); }))
      continue;  // branches off the route: its traffic moves away from the ego's path
    bool near = false;
    for (const Point2& q : l.center) near = near || distance(q, here) < reach;
    if (!near) continue;
    std::optional<std::pair<std::size_t, double>> conflict;  // (segment, fraction)
    double conflict_s = 0.0;
    const bool merges = std::any_of(l.successors.begin(), l.successors.end(), [&](ElementId n) { return contains(route, n); });
    if (merges) {
      const Projection p = frame.project(l.center.back());
      if (p.in_range && !p.ambiguous) conflict = {{l.center.size() - 2, 1.0}}, conflict_s = p.s;
    } else {
      proj.resize(l.center.size());
      frame.project(l.center, proj);
      for (std::size_t i = 0; i + 1 < proj.size() && !conflict; ++i) {
        const Projection &a = proj[i], &b = proj[i + 1];
        if (!a.in_range || !b.in_range || a.ambiguous || b.ambiguous || (a.d > 0.0) == (b.d > 0.0)) continue;
        if (std::abs(b.s - a.s) > 2.0 * distance(l.center[i], l.center[i + 1]) + 1.0) continue;  // not one branch
        const double f = a.d / (a.d - b.d);
        conflict = {{i, f}}, conflict_s = a.s + f * (b.s - a.s);
      }
    }
    if (!conflict || conflict_s < ego.s || conflict_s > s_end) continue;
    const auto [seg, f] = *conflict;
    const Point2 at = lerp(l.center[seg], l.center[seg + 1], f);
    std::vector<Point2> approach = hidden_approach(scenario, &l, seg, at, route, visible, st);
    if (approach.empty()) continue;
    // Its way: the hidden approach, then on along the lanelet and its first successor.
    Polyline way(approach);
    double to_conflict = way.s.back();
    std::vector<Point2> pts = approach;
    for (std::size_t i = seg + 1; i < l.center.size(); ++i) pts.push_back(l.center[i]);
    if (!l.successors.empty())
      if (const Lanelet* n = scenario.lanelet(l.successors.front()))
        for (std::size_t i = 1; i < n->center.size(); ++i) pts.push_back(n->center[i]);
    pts.erase(std::unique(pts.begin(), pts.end(), [](Point2 a, Point2 b) { return distance(a, b) < 1e-9; }), pts.end());
    if (pts.size() < 2) continue;
    way = Polyline(pts);
    Phantom ph;
    ph.prediction = phantom_record(next_id(), "car", 4.5, 1.8);
    ph.speed = scenario.speed_limit(std::span(&l.id, 1)).value_or(st.vehicle_speed);
    ph.conflict_s = conflict_s, ph.distance = to_conflict, ph.merges = merges;
    for (std::size_t i = 0; i < steps; ++i) {
      const double t = static_cast<double>(i) * dt;
      PredictedState ps;
      way.at(ph.speed * t, ps.position, ps.orientation);
      grown_covariance(ps, t, u);
      ph.prediction.states.push_back(ps);
    }
    out.push_back(std::move(ph));
  }
  return out;
}

double occlusion_speed_cap(std::span<const Phantom> phantoms, double s, double v, double half_length,
                           double half_width, const OcclusionSettings& st) {
  double cap = std::numeric_limits<double>::infinity();
  for (const Phantom& p : phantoms) {
    const double half = 0.5 * p.prediction.length;
    if (p.merges || p.conflict_s - half < s + half_length) continue;  // yields; beside or behind the ego
    // When could it be in the ego's way, and when has the ego passed the conflict at its speed?
    const double arrival = std::max(0.0, p.distance - half_width - half) / p.speed;
    const double cleared = (p.conflict_s - s + half_length + half) / std::max(v, 0.1);
    if (cleared < arrival - st.margin) continue;
    const double room = std::max(0.0, p.conflict_s - s - half_length - half - st.margin);
    cap = std::min(cap, std::sqrt(2.0 * st.deceleration * room));
  }
  return cap;
}

}  // namespace fastfrenet::planner
