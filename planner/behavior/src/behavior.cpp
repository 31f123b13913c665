#include "fastfrenet/behavior/behavior.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fastfrenet::planner {
namespace {

double distance(Point2 a, Point2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

/// How far inside the goal's velocity interval the targets aim from either end: a quarter of it, at most 1 m/s.
double velocity_margin(const Interval& v) { return std::min(1.0, 0.25 * (v.hi - v.lo)); }

/// Index of the centre-line vertex of `l` nearest to p.
std::size_t nearest_vertex(const Lanelet& l, Point2 p) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < l.center.size(); ++i)
    if (distance(l.center[i], p) < distance(l.center[best], p)) best = i;
  return best;
}

}  // namespace

std::string_view speed_reason_name(SpeedReason r) noexcept {
  switch (r) {
    case SpeedReason::cruise: return "cruise";
    case SpeedReason::goal_window: return "goal_window";
    case SpeedReason::following: return "following";
    case SpeedReason::overtaking: return "overtaking";
    case SpeedReason::route_end: return "route_end";
    case SpeedReason::red_light: return "red_light";
    case SpeedReason::red_light_passed: return "red_light_passed";
    case SpeedReason::goal_velocity: return "goal_velocity";
    case SpeedReason::curve: return "curve";
    case SpeedReason::goal_approach: return "goal_approach";
    case SpeedReason::speed_limit: return "speed_limit";
    case SpeedReason::occlusion: return "occlusion";
  }
  return "?";
}

std::pair<double, double> shape_half_extents(const std::vector<Shape>& shape) noexcept {
  double hl = 0.0, hw = 0.0;
  for (const Shape& s : shape) {
    switch (s.kind) {
      case Shape::Kind::rectangle: {
        // A child of a group may be rotated and offset: bound its corners in the obstacle frame.
        const double c = std::abs(std::cos(s.orientation)), n = std::abs(std::sin(s.orientation));
        hl = std::max(hl, std::abs(s.center.x) + 0.5 * (c * s.length + n * s.width));
        hw = std::max(hw, std::abs(s.center.y) + 0.5 * (n * s.length + c * s.width));
        break;
      }
      case Shape::Kind::circle:
        hl = std::max(hl, std::abs(s.center.x) + s.radius);
        hw = std::max(hw, std::abs(s.center.y) + s.radius);
        break;
      case Shape::Kind::polygon:
        for (const Point2& v : s.vertices) hl = std::max(hl, std::abs(v.x)), hw = std::max(hw, std::abs(v.y));
        break;
    }
  }
  return {hl, hw};
}

BehaviorPlanner::BehaviorPlanner(const Scenario& scenario, const PlanningProblem& problem, const Route& route,
                                 const CurvilinearFrame& frame, double cruise, double cap, double ego_length,
                                 double ego_width, std::vector<ElementId> skip, BehaviorSettings settings,
                                 double kappa_dot_max)
    : scenario_(&scenario), frame_(&frame), cruise_(cruise), cap_(std::max(cap, cruise)), ego_half_length_(0.5 * ego_length),
      ego_half_width_(0.5 * ego_width), skip_(std::move(skip)), settings_(settings), route_lanelets_(route.lanelets) {
  // The goals' entries along the route: the nearest projected mark of their shapes' centres or lanelets' centre
  // lines. The first goal with one gives the arrival speed (its velocity interval), the first timed one the window.
  for (const GoalState& g : problem.goals) {
    std::vector<Point2> marks;
    for (const Shape& sh : g.position) marks.push_back(sh.centre());
    for (ElementId id : g.lanelets)
      if (const Lanelet* l = scenario.lanelet(id)) marks.insert(marks.end(), l->center.begin(), l->center.end());
    std::optional<double> entry;
    for (const Point2& m : marks)
      if (const Projection p = frame.project(m); p.in_range && p.s >= frame.path_begin() && (!entry || p.s < *entry))
        entry = p.s;
    if (!entry) continue;
    if (!arrival_s_) arrival_s_ = entry, arrival_velocity_ = g.velocity;
    const bool timed = g.time_step && !goal_s_;
    if (timed) goal_s_ = entry, goal_time_ = g.time_step, goal_time_velocity_ = g.velocity;
    const bool had_region = approach_s_.has_value();
    if (!approach_s_ && !g.position.empty()) goal_extent(g.position);
    // A lanelet goal's region is its lanelets' outlines (the ego waits in them for the window, approaches their
    // velocity interval and, where the reference runs beside them, their centre).
    if (!approach_s_ && g.position.empty() && !g.lanelets.empty()) {
      std::vector<Shape> outlines;
      for (ElementId id : g.lanelets)
        if (const Lanelet* l = scenario.lanelet(id); l && !l->left.empty() && !l->right.empty()) {
          Shape sh;
          sh.kind = Shape::Kind::polygon;
          sh.vertices = l->left;
          sh.vertices.insert(sh.vertices.end(), l->right.rbegin(), l->right.rend());
          outlines.push_back(std::move(sh));
        }
      if (!outlines.empty()) goal_extent(outlines);
    }
    if (timed && !had_region && approach_s_) goal_region_ = approach_s_;
  }
  // Speed limits per route lanelet, where they lie along the frame.
  for (ElementId id : route_lanelets_) {
    const Lanelet* l = scenario.lanelet(id);
    const std::optional<double> limit = scenario.speed_limit(std::span(&id, 1));
    if (!l || !limit || l->center.size() < 2) continue;
    const Projection a = frame.project(l->center.front()), b = frame.project(l->center.back());
    if (a.in_range || b.in_range)
      limits_.push_back({a.in_range ? a.s : frame.s_min(), b.in_range ? b.s : frame.s_max(), *limit});
  }
  // Stop lines: CommonRoad 2020a places a lanelet's traffic lights at its end.
  for (ElementId id : route_lanelets_) {
    const Lanelet* l = scenario.lanelet(id);
    if (!l || l->traffic_lights.empty() || l->center.empty()) continue;
    const Projection p = frame.project(l->center.back());
    if (p.in_range) stop_lines_.push_back({p.s, l->traffic_lights});
  }
  std::sort(stop_lines_.begin(), stop_lines_.end(), [](const StopLine& a, const StopLine& b) { return a.s < b.s; });
  // Curve speed per knot of the (extended) path.
  const ReferencePath& path = frame.path();
  curve_speed_.assign(path.knots(), INFINITY);
  if (settings_.lateral_acceleration_max > 0.0)
    for (std::size_t i = 0; i < path.knots(); ++i) {
      const double k = std::abs(path.kappa()[i]), dk = std::abs(path.dkappa()[i]);
      double v = k > 1e-9 ? std::sqrt(settings_.lateral_acceleration_max / k) : INFINITY;
      if (dk > 1e-9) v = std::min(v, settings_.curve_rate_share * kappa_dot_max / dk);
      curve_speed_[i] = v;
    }
  // The pace's cap per knot interval: the lower curve speed of its two knots, and the speed limit of a zone that
  // contains either knot.
  std::vector<double> knot_cap = curve_speed_;
  for (std::size_t i = 0; i < knot_cap.size(); ++i) {
    const double s = path.s_begin() + static_cast<double>(i) * path.spacing();
    for (const LimitZone& z : limits_)
      if (s >= z.s_begin && s <= z.s_end) knot_cap[i] = std::min(knot_cap[i], z.limit);
  }
  pace_cap_.resize(knot_cap.size() - 1);
  for (std::size_t i = 0; i < pace_cap_.size(); ++i) pace_cap_[i] = std::min(knot_cap[i], knot_cap[i + 1]);
}

std::optional<double> BehaviorPlanner::pace_for(double s0, double s1, double t, double v0) const {
  const ReferencePath& path = frame_->path();
  if (s1 <= s0) return 0.0;
  if (t <= 0.0) return std::nullopt;
  const double h = path.spacing(), sb = path.s_begin();
  const std::size_t segments = pace_cap_.size();
  // Each knot interval's share of [s0, s1] at its cap; distance beyond the tabulated path (a goal past its end) is
  // driven at the pace itself.
  const double n = static_cast<double>(segments);
  const auto first = static_cast<std::size_t>(std::clamp(std::floor((s0 - sb) / h), 0.0, n));
  const auto last = static_cast<std::size_t>(std::clamp(std::ceil((s1 - sb) / h), 0.0, n));
  const double free_distance = std::max(0.0, std::min(s1, sb) - s0) + std::max(0.0, s1 - std::max(s0, path.s_end()));
  const double a = settings_.comfortable_deceleration;
  auto duration = [&](double v) {
    double time = free_distance / v;
    for (std::size_t i = first; i < last; ++i) {
      const double from = std::max(s0, sb + h * static_cast<double>(i));
      const double to = std::min(s1, sb + h * static_cast<double>(i + 1));
      if (to > from) time += (to - from) / std::min(v, pace_cap_[i]);
    }
    // Speeding up from v0 to v at the comfortable rate: the time lost against driving at v all the way (slowing
    // down gains some, left out: the ego then arrives a little early, which the wait inside the region absorbs).
    if (a > 0.0 && v > v0) time += (v - v0) * (v - v0) / (2.0 * a * v);
    return time;
  };
  double lo = 1e-3, hi = cap_;
  if (duration(hi) > t) {
    // The duration is convex in v (falling travel time plus a rising speed-up loss): the quickest pace may lie
    // below the cap. Find it; the pace wanted is the slowest that still arrives in time, below it.
    double a_lo = lo, a_hi = hi;
    for (int it = 0; it < 40 && a_hi - a_lo > 1e-3; ++it) {
      const double m1 = a_lo + (a_hi - a_lo) / 3.0, m2 = a_hi - (a_hi - a_lo) / 3.0;
      if (duration(m1) <= duration(m2))
        a_hi = m2;
      else
        a_lo = m1;
    }
    hi = 0.5 * (a_lo + a_hi);
    if (duration(hi) > t) return std::nullopt;
  }
  if (duration(lo) <= t) return lo;
  for (int it = 0; it < 40 && hi - lo > 1e-3; ++it) {
    const double mid = 0.5 * (lo + hi);
    (duration(mid) <= t ? hi : lo) = mid;
  }
  return hi;
}

void BehaviorPlanner::goal_extent(const std::vector<Shape>& shapes) {
  // The shapes' outlines (rectangle corners, circle's bounding square, polygon vertices) in frame coordinates.
  std::vector<Point2> outline;
  for (const Shape& sh : shapes) {
    if (sh.kind == Shape::Kind::polygon) {
      outline.insert(outline.end(), sh.vertices.begin(), sh.vertices.end());
      continue;
    }
    const double hl = sh.kind == Shape::Kind::circle ? sh.radius : 0.5 * sh.length;
    const double hw = sh.kind == Shape::Kind::circle ? sh.radius : 0.5 * sh.width;
    const double c = std::cos(sh.orientation), n = std::sin(sh.orientation);
    for (const double u : {-hl, hl})
      for (const double w : {-hw, hw}) outline.push_back({sh.center.x + c * u - n * w, sh.center.y + n * u + c * w});
  }
  Interval s{INFINITY, -INFINITY}, d{INFINITY, -INFINITY};
  for (const Point2& q : outline) {
    const Projection p = frame_->project(q);
    if (!p.in_range || p.ambiguous) return;  // not cleanly beside the route: no approach
    s.lo = std::min(s.lo, p.s), s.hi = std::max(s.hi, p.s), d.lo = std::min(d.lo, p.d), d.hi = std::max(d.hi, p.d);
  }
  if (outline.empty()) return;
  approach_s_ = s;
  // Aim at the centre where the reference passes outside the region or within a quarter of its width of an edge
  // (at most 0.3 m).
  const double margin = std::min(0.3, 0.25 * (d.hi - d.lo));
  if (d.lo + margin > 0.0 || d.hi - margin < 0.0) approach_d_ = 0.5 * (d.lo + d.hi);
}

std::vector<BehaviorPlanner::Other> BehaviorPlanner::others_at(int k, std::span<const Peer> peers) const {
  std::vector<Other> out;
  // One participant in frame coordinates: its centre projected, its velocity onto the path tangent at the foot
  // point, and conservative extents along the frame (a vehicle at an angle to the path covers more of it).
  auto add = [&](ElementId id, const State& st, double v, double hl, double hw) {
    if (!std::isfinite(st.position.x) || !std::isfinite(st.position.y)) return;
    const Projection p = frame_->project(st.position);
    if (!p.in_range || p.ambiguous) return;
    const double s0 = std::max(frame_->s_min(), p.s - 0.5), s1 = std::min(frame_->s_max(), p.s + 0.5);
    const Point2 a = frame_->to_cartesian(s0, 0.0), b = frame_->to_cartesian(s1, 0.0);
    const double len = distance(a, b);
    const double v_s = len > 0.0 ? v * (std::cos(st.orientation) * (b.x - a.x) + std::sin(st.orientation) * (b.y - a.y)) / len : 0.0;
    const double rel = len > 0.0 ? std::atan2(b.y - a.y, b.x - a.x) - st.orientation : 0.0;
    const double c = std::abs(std::cos(rel)), n = std::abs(std::sin(rel));
    out.push_back({id, p.s, p.d, v_s, c * hl + n * hw, n * hl + c * hw});
  };
  for (const Obstacle& o : scenario_->obstacles) {
    if (o.role != Obstacle::Role::static_obstacle && o.role != Obstacle::Role::dynamic_obstacle) continue;
    if (std::find(skip_.begin(), skip_.end(), o.id) != skip_.end()) continue;
    const std::optional<State> st = o.state_at(k);
    if (!st) continue;
    const auto [hl, hw] = shape_half_extents(o.shape);
    add(o.id, *st, o.role == Obstacle::Role::static_obstacle ? 0.0 : st->velocity, hl, hw);
  }
  for (const Peer& p : peers) add(p.prediction.id, p.now, p.now.velocity, 0.5 * p.prediction.length, 0.5 * p.prediction.width);
  return out;
}

BehaviorPlanner::PassingLane BehaviorPlanner::passing_lane(const Other& leader, const std::vector<Other>& others,
                                                          const kernels::FrenetState& x) const {
  // The lanes beside the leader: its lanelet's left neighbour (either direction: a rural road's oncoming lane) and,
  // where traffic passes on both sides, its right neighbour in the same direction. The first free one is used.
  const Point2 at = frame_->to_cartesian(leader.s, leader.d);
  std::vector<const Lanelet*> beside;
  for (ElementId id : lanelets_at(*scenario_, at)) {
    const Lanelet* l = scenario_->lanelet(id);
    if (!l) continue;
    if (l->adjacent_left)
      if (const Lanelet* n = scenario_->lanelet(l->adjacent_left->id)) beside.push_back(n);
    if (l->adjacent_right && l->adjacent_right->same_direction)
      if (const Lanelet* n = scenario_->lanelet(l->adjacent_right->id)) beside.push_back(n);
  }
  // The manoeuvre: from behind the leader to a standstill gap ahead of it, speeding up to the cruise speed at
  // overtake_acceleration (the ego is where that motion puts it, not at the cruise speed from the start).
  const double v_pass = std::max(cruise_, x.s_dot);
  const double acc = settings_.overtake_acceleration;
  const double t_ramp = acc > 0.0 ? (v_pass - x.s_dot) / acc : 0.0;
  auto ego_s = [&](double t) {  // arc length travelled after t seconds
    const double tr = std::min(t, t_ramp);
    return x.s_dot * tr + 0.5 * acc * tr * tr + v_pass * (t - tr);
  };
  const double relative = (leader.s - x.s) + 2.0 * (ego_half_length_ + leader.half_length) + settings_.standstill_gap;
  double t_pass = INFINITY;  // when the ego has gained `relative` on the leader
  for (double t = 0.0; t <= settings_.overtake_max_time + 1e-9; t += 0.25)
    if (ego_s(t) - std::max(0.0, leader.v_s) * t >= relative) {
      t_pass = t;
      break;
    }
  PassingLane result = PassingLane::absent;
  for (const Lanelet* lanelet : beside) {
    if (lanelet->center.empty() || lanelet->left.empty() || lanelet->right.empty()) continue;
    const std::size_t i = nearest_vertex(*lanelet, at);
    const Projection lane = frame_->project(lanelet->center[i]);
    if (!lane.in_range) continue;
    if (result == PassingLane::absent) result = PassingLane::busy;
    if (t_pass > settings_.overtake_max_time) continue;
    const double half_lane = 0.5 * distance(lanelet->left[std::min(i, lanelet->left.size() - 1)],
                                            lanelet->right[std::min(i, lanelet->right.size() - 1)]);
    const double t_end = t_pass + settings_.overtake_safety_time;
    bool free = true, moving_traffic = false;
    for (const Other& o : others) {
      if (o.id == leader.id || std::abs(o.d - lane.d) >= half_lane + o.half_width) continue;
      const double margin = ego_half_length_ + o.half_length + 2.0;
      for (double t = 0.0; free && t <= t_end + 1e-9; t += 0.25) {
        const double se = x.s + ego_s(t), so = o.s + o.v_s * t;
        const double ve = std::min(v_pass, x.s_dot + acc * t);
        // Approaching each other (ahead and slower, or behind and faster): keep the safety time at the closing
        // speed.
        const double closing = (so - se) * (ve - o.v_s) > 0.0 ? std::abs(ve - o.v_s) : 0.0;
        free = std::abs(se - so) >= margin + settings_.overtake_safety_time * closing;
      }
      if (!free) {
        moving_traffic = std::abs(o.v_s) >= 0.5;
        break;
      }
    }
    if (free) return PassingLane::free;
    if (!moving_traffic && result != PassingLane::busy_moving) result = PassingLane::busy_standing;
    if (moving_traffic) result = PassingLane::busy_moving;
  }
  return result;
}

SpeedDecision BehaviorPlanner::decide(int k, const kernels::FrenetState& x, std::span<const Peer> peers) const {
  SpeedDecision out;
  out.target = cruise_;
  auto lower = [&](double target, SpeedReason why) {
    if (target < out.target) out.target = std::max(0.0, target), out.reason = why;
  };
  bool late = false;  // cruise would arrive after the goal's time window (the hurry below)
  if (goal_s_ && goal_time_) {  // arrive within the goal's time window, not before
    const double to_go = *goal_s_ - x.s;
    // Aim a little after the window opens (half the window, at most goal_arrival_margin): early enough for the
    // window's end, late enough not to be early.
    const double margin = std::min(0.5 * (goal_time_->hi - goal_time_->lo) * scenario_->dt, settings_.goal_arrival_margin);
    // Where the goal allows waiting (no velocity interval above standstill), aim goal_early_lead seconds before
    // that: the ego then waits inside the region for the window (below), instead of trailing the pace and
    // arriving a step late in windows of one or two steps.
    const bool may_wait = !goal_time_velocity_ || goal_time_velocity_->lo <= 0.0;
    const double t_mid = (goal_time_->lo - k) * scenario_->dt + margin - (may_wait ? settings_.goal_early_lead : 0.0);
    const double t_end = 0.9 * (goal_time_->hi - k) * scenario_->dt;  // a tenth of the time left as margin
    // The pace aims into the region (goal_aim_fraction); entering it in time is what the hurry below asks for.
    double aim = *goal_s_;
    if (goal_region_ && goal_region_->hi - settings_.goal_hold_margin > goal_region_->lo)
      aim = std::max(aim, goal_region_->lo + settings_.goal_aim_fraction *
                                                 (goal_region_->hi - settings_.goal_hold_margin - goal_region_->lo));
    if (aim > x.s && t_mid > 0.5)
      if (const std::optional<double> pace = pace_for(x.s, aim, t_mid, x.s_dot))
        lower(*pace, SpeedReason::goal_window);
    // Cruise would arrive after the window: faster, up to the cap.
    if (to_go > 0.0 && t_end > 0.1) {
      const double hurry = pace_for(x.s, *goal_s_, t_end, x.s_dot).value_or(cap_);
      if (hurry > cruise_) out.target = hurry, out.reason = SpeedReason::goal_window, late = true;
    }
  }
  // Speed limits: the one here, and lower ones ahead braked for.
  for (const LimitZone& z : limits_) {
    if (x.s > z.s_end) continue;
    const double ahead = std::max(0.0, z.s_begin - x.s);
    lower(std::sqrt(z.limit * z.limit + 2.0 * settings_.comfortable_deceleration * ahead), SpeedReason::speed_limit);
  }
  // The nearest obstacle ahead in the ego's corridor.
  const std::vector<Other> others = others_at(k, peers);
  const Other* leader = nullptr;
  double gap = std::numeric_limits<double>::infinity();
  for (const Other& o : others) {
    if (o.v_s < -1.0) continue;  // oncoming: the cost terms and the collision check handle it, not following
    if (std::abs(o.d - x.d) >= ego_half_width_ + o.half_width + settings_.corridor_margin) continue;
    const double g = o.s - x.s - ego_half_length_ - o.half_length;
    if (o.s <= x.s || g > settings_.lookahead || g >= gap) continue;
    leader = &o, gap = g;
  }
  if (leader) {
    out.leader = leader->id, out.gap = gap;
    const double v_l = std::max(0.0, leader->v_s);
    const bool moving = v_l >= 1.0;
    const bool faster = cruise_ - v_l >= settings_.overtake_min_speed_gain;
    const PassingLane lane = settings_.overtake && faster ? passing_lane(*leader, others, x) : PassingLane::busy;
    // Static obstacles with no lane beside them: the sampled offsets may still pass them within the road; the
    // collision check decides, no stop is forced. Otherwise a vehicle that cannot be passed is followed at the
    // time gap, and a static one waited behind.
    // A standing obstacle beside a standing leader (vehicles parked on both sides) does not force a stop either:
    // the gap between them is the collision check's to judge.
    if (lane == PassingLane::free || (!moving && (lane == PassingLane::absent || lane == PassingLane::busy_standing))) {
      if (out.reason == SpeedReason::cruise) out.reason = SpeedReason::overtaking;
    } else {
      // Late for the goal's window: closer (late_time_gap).
      const double time_gap = late ? std::min(settings_.time_gap, settings_.late_time_gap) : settings_.time_gap;
      const double wanted = settings_.standstill_gap + time_gap * v_l;
      lower(v_l + settings_.gap_gain * (gap - wanted), SpeedReason::following);
    }
  }
  const double a = settings_.comfortable_deceleration;
  // Arrive inside the goal's velocity interval: brake on the way in towards its upper end (less the margin the
  // approach keeps from the lower one), reached where the goal region begins.
  if (arrival_s_ && arrival_velocity_) {
    const Interval v = *arrival_velocity_;
    const double hi = std::max(0.0, v.hi - velocity_margin(v));
    // Previewed by goal_velocity_preview at the current speed: the velocity-offset cost averages over the horizon,
    // so a target taken at the ego's own position is followed late.
    const double entry = approach_s_ ? approach_s_->lo : *arrival_s_;
    const double dist = std::max(0.0, entry - x.s - settings_.goal_velocity_preview * x.s_dot);
    lower(std::sqrt(hi * hi + 2.0 * a * dist), SpeedReason::goal_velocity);
  }
  // Curves ahead: every knot within the distance needed to brake from the current target.
  if (!curve_speed_.empty() && out.target > 0.0) {
    const ReferencePath& path = frame_->path();
    // Previewed by curve_preview at the current speed (as the goal velocity is): the velocity-offset cost averages
    // over the horizon, and a target taken at the ego's own position had it enter turns faster than their speed.
    const double preview = settings_.curve_preview * std::max(0.0, x.s_dot);
    const double reach = out.target * out.target / (2.0 * a) + out.target + preview;  // braking, a second, the preview
    const auto first = static_cast<std::size_t>(std::max(0.0, (x.s - path.s_begin()) / path.spacing()));
    const std::size_t last = std::min(path.knots(), first + static_cast<std::size_t>(reach / path.spacing()) + 2);
    for (std::size_t i = first; i < last; ++i) {
      const double ahead = std::max(0.0, path.s_begin() + static_cast<double>(i) * path.spacing() - x.s - preview);
      lower(std::sqrt(curve_speed_[i] * curve_speed_[i] + 2.0 * a * ahead), SpeedReason::curve);
    }
  }
  // Approaching the goal region: its velocity interval (where only following at the time gap or the window's pace
  // hold the ego back) and its lateral position.
  const double reach = std::max(settings_.goal_approach_min_distance, settings_.goal_approach_time * x.s_dot);
  if (approach_s_ && settings_.goal_approach_time > 0.0 && x.s >= approach_s_->lo - reach && x.s <= approach_s_->hi) {
    out.lateral_target = approach_d_;
    const bool held_back = out.reason == SpeedReason::following || out.reason == SpeedReason::goal_window ||
                           out.reason == SpeedReason::cruise;
    if (arrival_velocity_ && held_back && (!leader || gap > settings_.standstill_gap)) {
      const Interval v = *arrival_velocity_;
      const double wanted = std::min(v.lo + velocity_margin(v), v.hi);
      if (wanted > out.target) out.target = wanted, out.reason = SpeedReason::goal_approach;
    }
  }
  // Inside the goal region before its time interval opens: stay in it until then, slowing down (to a stop if need
  // be); a run ends only at a state that meets every goal condition, its time included.
  if (goal_time_ && approach_s_ && k < goal_time_->lo && x.s >= approach_s_->lo && x.s <= approach_s_->hi) {
    const double room = std::max(0.0, approach_s_->hi - x.s - settings_.goal_hold_margin);
    const double until_open = std::max(goal_time_->lo - k, 1.0) * scenario_->dt;
    if (room / until_open < out.target) out.target = room / until_open, out.reason = SpeedReason::goal_window;
  }
  // The route's end is stopped at once no goal lies ahead before it: a goal reached ends the run, and recorded maps
  // often end a few metres after a goal that must be passed at speed.
  const bool goal_ahead = arrival_s_ && x.s < (approach_s_ ? approach_s_->hi : *arrival_s_);
  if (settings_.stop_at_route_end && !goal_ahead) {
    const double room = frame_->path_end() - settings_.stop_margin - ego_half_length_ - x.s;
    lower(std::sqrt(2.0 * a * std::max(0.0, room)),
          SpeedReason::route_end);  // the front bumper stops stop_margin before the end (x.s is the centre)
    // And a wall at the end, as at a red light, while the ego can stop before it: the target alone is followed
    // late (the cheapest candidates brake gently at first), and the checker's road is closed at the map's end
    // (USA_US101-24_2 / -26_2: time-only goals, the end of the map reached at 11 m/s before the goal's time).
    if (x.s_dot * x.s_dot <= 2.0 * settings_.red_light_max_deceleration * std::max(0.0, room + settings_.stop_margin) + 1.0)
      out.stop_line_s = frame_->path_end();
  }
  for (const StopLine& line : stop_lines_) {
    // The front bumper stops stop_margin before the line (x.s is the centre).
    const double dist = line.s - settings_.stop_margin - ego_half_length_ - x.s;
    if (dist < -settings_.stop_margin) continue;  // already past it
    bool red = false, yellow = false;
    for (ElementId id : line.lights)
      for (const TrafficLight& tl : scenario_->traffic_lights)
        if (tl.id == id && tl.active) {
          const auto c = tl.color_at(k);
          red = red || c == TrafficLight::Color::red || c == TrafficLight::Color::red_yellow;
          yellow = yellow || c == TrafficLight::Color::yellow;
        }
    const double v2 = x.s_dot * x.s_dot, room = std::max(0.0, dist);
    // Stoppable: before the line itself (the margin is the aim, not the limit); creeping at walking pace counts.
    const double to_line = std::max(0.0, dist + settings_.stop_margin);
    if (red && v2 <= 2.0 * settings_.red_light_max_deceleration * to_line + 1.0) {
      // Stoppable within the limit: the comfortable stopping profile up to twice the comfortable deceleration,
      // else stop now (target 0: the velocity cost then pulls towards the hardest braking sampled).
      const double target = v2 <= 4.0 * a * room ? std::sqrt(2.0 * a * room) : 0.0;
      if (target < out.target) out.target = target, out.reason = SpeedReason::red_light;
      out.stop_line_s = line.s;
    } else if (red) {
      out.reason = SpeedReason::red_light_passed;  // cannot stop before the line: said, not silent
    } else if (yellow && v2 <= 4.0 * a * room) {
      // Too close to stop at twice the comfortable deceleration: go through (the light turned while arriving).
      lower(std::sqrt(2.0 * a * room), SpeedReason::red_light);
    }
    break;  // only the next stop line matters
  }
  // Curves: a box whose centre follows the reference sticks out of the curve's outer side by (l/2)^2 / (2R) at
  // both ends, and a kinematic single-track body turns outward of its centre's course as well; a centre l^2 kappa / 8
  // towards the curve's inside centres the box in the lane. The distance-to-reference cost aims there, with the
  // strongest curvature within the next second (at least 5 m).
  if (!out.lateral_target && settings_.curve_offset) {
    const ReferencePath& path = frame_->path();
    const double ahead = std::max(5.0, x.s_dot);
    const auto first = static_cast<std::size_t>(std::clamp((x.s - path.s_begin()) / path.spacing(), 0.0,
                                                           static_cast<double>(path.knots() - 1)));
    const std::size_t last = std::min(path.knots(), first + static_cast<std::size_t>(ahead / path.spacing()) + 1);
    double kappa = 0.0;
    for (std::size_t i = first; i < last; ++i)
      if (std::abs(path.kappa()[i]) > std::abs(kappa)) kappa = path.kappa()[i];
    const double l = 2.0 * ego_half_length_;
    const double offset = std::clamp(kappa * l * l / 8.0, -settings_.curve_offset_max, settings_.curve_offset_max);
    if (std::abs(offset) >= 0.05) out.lateral_target = offset;
  }
  return out;
}

}  // namespace fastfrenet::planner
