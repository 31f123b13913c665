#include "fastfrenet/planner/collision.hpp"

#include <cmath>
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

std::vector<RoundedConvex> ego_boxes(const PoseSequence& p) {
  require(p.y.size() == p.size() && p.heading.size() == p.size(), "pose sequence columns differ in length");
  require(std::isfinite(p.half_length) && p.half_length > 0.0 && std::isfinite(p.half_width) && p.half_width > 0.0,
          "ego half length and width must be finite and > 0");
  std::vector<RoundedConvex> boxes(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    require(std::isfinite(p.x[i]) && std::isfinite(p.y[i]) && std::isfinite(p.heading[i]),
            "ego pose " + std::to_string(i) + " is not finite");
    boxes[i] = oriented_box({p.x[i], p.y[i]}, std::cos(p.heading[i]), std::sin(p.heading[i]), p.half_length,
                            p.half_width);
  }
  return boxes;
}

CollisionChecker::CollisionChecker(std::size_t steps)
    : steps_(steps), intervals_(steps > 1 ? steps - 1 : 1), staged_(intervals_) {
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

void CollisionChecker::add_obstacle(ElementId id, const std::vector<std::vector<RoundedConvex>>& per_step) {
  require(per_step.size() == steps_, "obstacle " + std::to_string(id) + " has " + std::to_string(per_step.size()) +
                                         " steps, the checker " + std::to_string(steps_));
  const auto owner = static_cast<std::uint32_t>(ids_.size());
  ids_.push_back(id);
  finalized_ = false;
  if (steps_ == 1) {
    for (const RoundedConvex& p : per_step[0]) staged_[0].push_back({owner, p});
    return;
  }
  for (std::size_t i = 0; i + 1 < steps_; ++i) {
    const auto& a = per_step[i];
    const auto& b = per_step[i + 1];
    if (a.empty() && b.empty()) continue;
    if (a.size() == b.size()) {  // the same pieces moved: sweep each
      for (std::size_t k = 0; k < a.size(); ++k) staged_[i].push_back({owner, swept(a[k], b[k])});
    } else {  // appearing, vanishing or changing shape: both ends, conservatively
      for (const RoundedConvex& p : a) staged_[i].push_back({owner, p});
      for (const RoundedConvex& p : b) staged_[i].push_back({owner, p});
    }
  }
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
  finalized_ = true;
}

std::optional<CollisionChecker::Hit> CollisionChecker::first_collision(const PoseSequence& ego) const {
  require(finalized_, "call finalize() after adding obstacles");
  require(ego.size() == steps_, "ego trajectory has " + std::to_string(ego.size()) + " points, the checker " +
                                    std::to_string(steps_) + " steps");
  const std::vector<RoundedConvex> boxes = ego_boxes(ego);
  std::vector<std::uint8_t> near;
  for (std::size_t i = 0; i < intervals_; ++i) {
    const std::uint32_t b0 = begin_[i], b1 = begin_[i + 1];
    if (b0 == b1) continue;
    const RoundedConvex sweep = steps_ == 1 ? boxes[0] : swept(boxes[i], boxes[i + 1]);
    Point2 c;
    double r;
    sweep.bounding_circle(c, r);
    // Broadphase: bounding circles over the SoA columns, a branch-free loop the compiler vectorises.
    near.resize(b1 - b0);
    const double* cx = cx_.data() + b0;
    const double* cy = cy_.data() + b0;
    const double* rad = r_.data() + b0;
    for (std::size_t k = 0; k < near.size(); ++k) {
      const double dx = cx[k] - c.x, dy = cy[k] - c.y, rr = rad[k] + r;
      near[k] = dx * dx + dy * dy <= rr * rr;
    }
    for (std::size_t k = 0; k < near.size(); ++k)
      if (near[k] && intersects(sweep, pieces_[b0 + k])) return Hit{i, ids_[owner_[b0 + k]]};
  }
  return std::nullopt;
}

}  // namespace fastfrenet::planner
