#include "fastfrenet/funnel/collision.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "fastfrenet/kernels/errors.hpp"

namespace fastfrenet::planner {
namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw InvalidInput("collision checker: " + message);
}

/// Convex pieces of a world-frame shape (rectangles and circles one each, polygons their triangles).
void append_pieces(const Shape& s, std::vector<RoundedConvex>& out) {
  switch (s.kind) {
    case Shape::Kind::rectangle:
      out.push_back(oriented_box(s.center, std::cos(s.orientation), std::sin(s.orientation), 0.5 * s.length,
                                 0.5 * s.width));
      break;
    case Shape::Kind::circle: {
      RoundedConvex c;
      c.n = 1, c.v[0] = s.center, c.radius = s.radius;
      out.push_back(c);
      break;
    }
    case Shape::Kind::polygon:
      for (const auto& t : triangulate(s.vertices)) out.push_back(convex_hull(t));
      break;
  }
}

}  // namespace

void CollisionChecker::append_inner_disks(const std::vector<RoundedConvex>& pieces, std::vector<Disk>& out) {
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const std::size_t first = out.size();
    append_inner_disks(pieces[k], out);
    for (std::size_t j = first; j < out.size(); ++j) out[j].piece = static_cast<std::uint32_t>(k);
  }
}

void CollisionChecker::append_inner_disks(const RoundedConvex& p, std::vector<Disk>& out) {
  Point2 c{};
  for (const Point2& q : p.points()) c.x += q.x, c.y += q.y;
  c = {c.x / p.n, c.y / p.n};
  if (p.n == 4) {  // a box (oriented_box): three disks of half its short side along its long side
    const Point2 a = p.v[0], b = p.v[1], d = p.v[3];
    const double e1 = std::hypot(b.x - a.x, b.y - a.y), e2 = std::hypot(d.x - a.x, d.y - a.y);
    const bool rectangular = std::abs((b.x - a.x) * (d.x - a.x) + (b.y - a.y) * (d.y - a.y)) <= 1e-9 * (1.0 + e1 * e2);
    if (rectangular && e1 > 0.0 && e2 > 0.0) {
      const double hl = 0.5 * std::max(e1, e2), hw = 0.5 * std::min(e1, e2);
      const Point2 axis = e1 >= e2 ? Point2{(b.x - a.x) / e1, (b.y - a.y) / e1} : Point2{(d.x - a.x) / e2, (d.y - a.y) / e2};
      for (int j = -1; j <= 1; ++j)
        out.push_back({{c.x + j * (hl - hw) * axis.x, c.y + j * (hl - hw) * axis.y}, hw + p.radius});
      return;
    }
  }
  // Any other convex piece: the disk at the vertex centroid out to its nearest edge.
  double r = p.n >= 3 ? std::numeric_limits<double>::infinity() : 0.0;
  for (std::size_t k = 0; p.n >= 3 && k < p.n; ++k) {
    const Point2 a = p.v[k], b = p.v[(k + 1) % p.n];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len > 0.0) r = std::min(r, std::abs((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)) / len);
  }
  if (!std::isfinite(r)) r = 0.0;
  out.push_back({c, r + p.radius});
}

void validate_poses(const PoseSequence& p) {
  require(p.y.size() == p.size() && p.heading.size() == p.size(), "pose sequence columns differ in length");
  require(std::isfinite(p.half_length) && p.half_length > 0.0 && std::isfinite(p.half_width) && p.half_width > 0.0,
          "ego half length and width must be finite and > 0");
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!(std::isfinite(p.x[i]) && std::isfinite(p.y[i]) && std::isfinite(p.heading[i])))
      throw InvalidInput("collision checker: ego pose " + std::to_string(i) + " is not finite");
}

std::vector<RoundedConvex> ego_boxes(const PoseSequence& p) {
  validate_poses(p);
  std::vector<RoundedConvex> boxes(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    boxes[i] = oriented_box({p.x[i], p.y[i]}, std::cos(p.heading[i]), std::sin(p.heading[i]), p.half_length,
                            p.half_width);
  return boxes;
}

CollisionChecker::CollisionChecker(std::size_t steps)
    : steps_(steps), intervals_(steps > 1 ? steps - 1 : 1), staged_(intervals_), inner_staged_(steps) {
  require(steps >= 1, "needs at least one time step");
}

CollisionChecker CollisionChecker::from_scenario(const Scenario& scenario, int first_step, std::size_t steps,
                                                 std::span<const ElementId> skip) {
  CollisionChecker c(steps);
  std::vector<std::vector<RoundedConvex>> per_step(steps);
  for (const Obstacle& o : scenario.obstacles) {
    bool skipped = false;
    for (ElementId id : skip) skipped = skipped || id == o.id;
    if (skipped) continue;
    bool any = false;
    for (std::size_t i = 0; i < steps; ++i) {
      per_step[i].clear();
      for (const Shape& s : o.occupancy_at(first_step + static_cast<int>(i))) append_pieces(s, per_step[i]);
      any = any || !per_step[i].empty();
    }
    if (any) c.add_obstacle(o.id, per_step);
  }
  c.finalize();
  return c;
}

CollisionChecker CollisionChecker::from_predictions(const std::vector<PredictedObstacle>& obstacles,
                                                    std::size_t steps) {
  CollisionChecker c(steps);
  for (const PredictedObstacle& o : obstacles) {
    require(o.states.size() == steps, "prediction of obstacle " + std::to_string(o.id) + " has " +
                                          std::to_string(o.states.size()) + " steps, the checker " + std::to_string(steps));
    c.add_prediction(o);
  }
  c.finalize();
  return c;
}

void CollisionChecker::add_prediction(const PredictedObstacle& o) {
  require(o.states.size() >= steps_, "prediction of obstacle " + std::to_string(o.id) + " has " +
                                         std::to_string(o.states.size()) + " steps, the checker " + std::to_string(steps_));
  require(std::isfinite(o.length) && o.length > 0.0 && std::isfinite(o.width) && o.width > 0.0,
          "obstacle " + std::to_string(o.id) + " needs a length and width > 0");
  std::vector<std::vector<RoundedConvex>> per_step(steps_);
  for (std::size_t i = 0; i < steps_; ++i)
    if (const auto& st = o.states[i])
      per_step[i].push_back(oriented_box(st->position, std::cos(st->orientation), std::sin(st->orientation),
                                         0.5 * o.length, 0.5 * o.width));
  add_obstacle(o.id, per_step);
}

void CollisionChecker::add_obstacle(ElementId id, const std::vector<std::vector<RoundedConvex>>& per_step) {
  require(per_step.size() == steps_, "obstacle " + std::to_string(id) + " has " + std::to_string(per_step.size()) +
                                         " steps, the checker " + std::to_string(steps_));
  const auto owner = static_cast<std::uint32_t>(ids_.size());
  ids_.push_back(id);
  finalized_ = false;
  for (std::size_t i = 0; i < steps_; ++i) {
    const std::size_t first = inner_staged_[i].size();
    append_inner_disks(per_step[i], inner_staged_[i]);
    for (std::size_t k = first; k < inner_staged_[i].size(); ++k) inner_staged_[i][k].owner = owner;
  }
  if (steps_ == 1) {
    for (const RoundedConvex& p : per_step[0]) staged_[0].push_back({owner, p});
    return;
  }
  for (std::size_t i = 0; i + 1 < steps_; ++i)
    stage_interval(per_step[i], per_step[i + 1], [&](const RoundedConvex& p) { staged_[i].push_back({owner, p}); });
}

template <class Out>
void CollisionChecker::stage_interval(const std::vector<RoundedConvex>& a, const std::vector<RoundedConvex>& b,
                                      const Out& out) {
  if (a.empty() && b.empty()) return;
  if (a.size() == b.size()) {  // the same pieces moved: sweep each
    for (std::size_t k = 0; k < a.size(); ++k) out(swept(a[k], b[k]));
  } else {  // appearing, vanishing or changing shape: both ends, conservatively
    for (const RoundedConvex& p : a) out(p);
    for (const RoundedConvex& p : b) out(p);
  }
}

OccupancyCache::OccupancyCache(const Scenario& scenario)
    : scenario_(&scenario), obstacles_(scenario.obstacles.size()) {}

OccupancyCache::Step& OccupancyCache::slot(std::size_t index, int t) {
  PerObstacle& o = obstacles_.at(index);
  if (o.steps.empty()) o.base = t;
  if (t < o.base) {  // earlier than anything cached: make room in front
    o.steps.insert(o.steps.begin(), static_cast<std::size_t>(o.base - t), Step{});
    o.base = t;
  }
  const auto at = static_cast<std::size_t>(t - o.base);
  if (at >= o.steps.size()) o.steps.resize(at + 1);
  return o.steps[at];
}

const OccupancyCache::Step& OccupancyCache::at(std::size_t index, int t, bool with_sweep) {
  Step& s = slot(index, t);
  if (!s.ready) {
    for (const Shape& shape : scenario_->obstacles[index].occupancy_at(t)) append_pieces(shape, s.pieces);
    std::vector<CollisionChecker::Disk> disks;
    CollisionChecker::append_inner_disks(s.pieces, disks);
    for (const auto& d : disks) s.inner.push_back({d.centre, d.radius, d.piece});
    s.ready = true;
  }
  if (with_sweep && !s.swept_ready) {
    const Step& next = at(index, t + 1, false);
    Step& again = slot(index, t);  // `at` may have grown the vector
    CollisionChecker::stage_interval(again.pieces, next.pieces, [&](const RoundedConvex& p) { again.swept.push_back(p); });
    again.swept_ready = true;
    return again;
  }
  return s;
}

CollisionChecker CollisionChecker::from_scenario(const Scenario& scenario, int first_step, std::size_t steps,
                                                 std::span<const ElementId> skip, OccupancyCache& cache) {
  CollisionChecker c(steps);
  c.assign_from_scenario(scenario, first_step, skip, cache);
  return c;
}

void CollisionChecker::clear() {
  ids_.clear();
  for (auto& s : staged_) s.clear();
  for (auto& s : inner_staged_) s.clear();
  finalized_ = false;
}

void CollisionChecker::assign_from_scenario(const Scenario& scenario, int first_step, std::span<const ElementId> skip,
                                            OccupancyCache& cache) {
  clear();
  for (std::size_t idx = 0; idx < scenario.obstacles.size(); ++idx) {
    const Obstacle& o = scenario.obstacles[idx];
    if (std::find(skip.begin(), skip.end(), o.id) != skip.end()) continue;
    bool any = false;
    for (std::size_t i = 0; i < steps_ && !any; ++i) any = !cache.at(idx, first_step + static_cast<int>(i), false).pieces.empty();
    if (!any) continue;
    const auto owner = static_cast<std::uint32_t>(ids_.size());
    ids_.push_back(o.id);
    finalized_ = false;
    for (std::size_t i = 0; i < steps_; ++i) {
      const bool sweep = steps_ > 1 && i + 1 < steps_;
      const OccupancyCache::Step& st = cache.at(idx, first_step + static_cast<int>(i), sweep);
      for (const auto& d : st.inner) inner_staged_[i].push_back({d.centre, d.radius, owner, d.piece});
      if (steps_ == 1)
        for (const RoundedConvex& p : st.pieces) staged_[0].push_back({owner, p});
      else if (sweep)
        for (const RoundedConvex& p : st.swept) staged_[i].push_back({owner, p});
    }
  }
  finalize();
}

void CollisionChecker::finalize() {
  begin_.assign(intervals_ + 1, 0);
  pieces_.clear(), cx_.clear(), cy_.clear(), r_.clear(), owner_.clear();
  for (std::size_t i = 0; i < intervals_; ++i) {
    begin_[i] = static_cast<std::uint32_t>(pieces_.size());
    for (const auto& [owner, piece] : staged_[i]) {
      Point2 c;
      double r;
      piece.bounding_circle(c, r);
      pieces_.push_back(piece), cx_.push_back(c.x), cy_.push_back(c.y), r_.push_back(r), owner_.push_back(owner);
    }
  }
  begin_[intervals_] = static_cast<std::uint32_t>(pieces_.size());
  // Cleared, not replaced: a reused checker keeps the memory.
  disks_.inner_begin.clear(), disks_.inner_x.clear(), disks_.inner_y.clear(), disks_.inner_r.clear();
  disks_.inner_owner.clear(), disks_.inner_prev.clear();
  disks_.outer_begin.assign(begin_.begin(), begin_.end());
  disks_.outer_x = cx_, disks_.outer_y = cy_, disks_.outer_r = r_, disks_.outer_owner = owner_;
  disks_.owners = static_cast<std::uint32_t>(ids_.size());
  disks_.inner_begin.push_back(0);
  for (std::size_t i = 0; i < steps_; ++i) {
    for (const Disk& d : inner_staged_[i]) {
      disks_.inner_x.push_back(d.centre.x), disks_.inner_y.push_back(d.centre.y), disks_.inner_r.push_back(d.radius);
      disks_.inner_owner.push_back(d.owner);
    }
    disks_.inner_begin.push_back(static_cast<std::uint32_t>(disks_.inner_x.size()));
  }
  link_inner_disks();
  finalized_ = true;
}

// A disk that moves less than this in a step (m) gets no inner_prev: between the steps of a standing or slow
// obstacle the ego's capsules at the two ends already leave little unproven, and the sweep tests cost time in every
// vector near it.
constexpr double kMinSweepMove = 0.3;

void CollisionChecker::link_inner_disks() {
  // Each step's disks lie owner by owner, owners ascending. An owner's disks at i - 1 and i correspond one to one
  // when they come from the same pieces in the same order (the same piece index at every position): then the
  // pieces are as many at both steps and stage_interval swept piece k of i - 1 with piece k of i, whose hull holds
  // disk j at both ends.
  disks_.inner_prev.assign(disks_.inner_x.size(), kernels::kNoPreviousDisk);
  if (steps_ < 2) return;
  for (std::size_t i = 1; i < steps_; ++i) {
    const std::vector<Disk>& before = inner_staged_[i - 1];
    const std::vector<Disk>& now = inner_staged_[i];
    const std::uint32_t base_before = disks_.inner_begin[i - 1], base_now = disks_.inner_begin[i];
    std::size_t a = 0;
    for (std::size_t b = 0; b < now.size();) {
      const std::uint32_t owner = now[b].owner;
      std::size_t b1 = b;
      while (b1 < now.size() && now[b1].owner == owner) ++b1;
      while (a < before.size() && before[a].owner < owner) ++a;
      std::size_t a1 = a;
      while (a1 < before.size() && before[a1].owner == owner) ++a1;
      bool same = a1 - a == b1 - b;
      for (std::size_t j = 0; same && j < b1 - b; ++j) same = before[a + j].piece == now[b + j].piece;
      if (same)
        for (std::size_t j = 0; j < b1 - b; ++j) {
          const Point2 p = before[a + j].centre, q = now[b + j].centre;
          const double dx = q.x - p.x, dy = q.y - p.y;
          if (dx * dx + dy * dy >= kMinSweepMove * kMinSweepMove)
            disks_.inner_prev[base_now + b + j] = base_before + static_cast<std::uint32_t>(a + j);
        }
      a = a1, b = b1;
    }
  }
}

const kernels::CollisionScreenDisks& CollisionChecker::screen_disks() const {
  require(finalized_, "call finalize() after adding obstacles");
  return disks_;
}

void CollisionChecker::validate_query(const PoseSequence& ego) const {
  require(finalized_, "call finalize() after adding obstacles");
  require(ego.size() == steps_, "ego trajectory has " + std::to_string(ego.size()) + " points, the checker " +
                                    std::to_string(steps_) + " steps");
  validate_poses(ego);  // the boxes themselves are built only for intervals that pass the broadphase
}

std::optional<CollisionChecker::Hit> CollisionChecker::interval_hit(const PoseSequence& ego, std::size_t i,
                                                                    std::vector<std::uint8_t>& near) const {
  const std::uint32_t b0 = begin_[i], b1 = begin_[i + 1];
  if (b0 == b1) return std::nullopt;
  // Broadphase: the ego's sweep lies in the disk around the midpoint of its two centres, radius the box's
  // circumradius plus half the displacement; a branch-free loop over the SoA circles (vectorised).
  const double outer = std::hypot(ego.half_length, ego.half_width);
  const std::size_t j = steps_ == 1 ? 0 : i + 1;
  const Point2 c{0.5 * (ego.x[i] + ego.x[j]), 0.5 * (ego.y[i] + ego.y[j])};
  const double r = outer + 0.5 * std::hypot(ego.x[j] - ego.x[i], ego.y[j] - ego.y[i]);
  near.resize(b1 - b0);
  const double* cx = cx_.data() + b0;
  const double* cy = cy_.data() + b0;
  const double* rad = r_.data() + b0;
  bool any = false;
  for (std::size_t k = 0; k < near.size(); ++k) {
    const double dx = cx[k] - c.x, dy = cy[k] - c.y, rr = rad[k] + r;
    near[k] = dx * dx + dy * dy <= rr * rr;
    any |= near[k] != 0;
  }
  if (!any) return std::nullopt;
  auto box_at = [&](std::size_t q) {
    return oriented_box({ego.x[q], ego.y[q]}, std::cos(ego.heading[q]), std::sin(ego.heading[q]), ego.half_length,
                        ego.half_width);
  };
  const RoundedConvex sweep = steps_ == 1 ? box_at(0) : swept(box_at(i), box_at(i + 1));
  for (std::size_t k = 0; k < near.size(); ++k)
    if (near[k] && intersects(sweep, pieces_[b0 + k])) return Hit{i, ids_[owner_[b0 + k]]};
  return std::nullopt;
}

std::optional<CollisionChecker::Hit> CollisionChecker::first_collision(const PoseSequence& ego,
                                                                       std::size_t first_interval) const {
  validate_query(ego);
  std::vector<std::uint8_t> near;
  for (std::size_t i = first_interval; i < intervals_; ++i)
    if (const auto hit = interval_hit(ego, i, near)) return hit;
  return std::nullopt;
}

bool CollisionChecker::collides(const PoseSequence& ego, std::size_t first_interval, std::size_t* hint) const {
  validate_query(ego);
  std::vector<std::uint8_t> near;
  const std::size_t tried = hint != nullptr && *hint >= first_interval && *hint < intervals_ ? *hint : intervals_;
  if (tried < intervals_ && interval_hit(ego, tried, near)) return true;
  for (std::size_t i = first_interval; i < intervals_; ++i)
    if (i != tried && interval_hit(ego, i, near)) {
      if (hint != nullptr) *hint = i;
      return true;
    }
  return false;
}

}  // namespace fastfrenet::planner
