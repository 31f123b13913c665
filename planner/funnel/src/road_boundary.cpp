#include "fastfrenet/funnel/road_boundary.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <optional>

#include "fastfrenet/kernels/errors.hpp"

namespace fastfrenet::planner {
namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw InvalidInput("road boundary: " + message);
}

bool drivable(const Lanelet& l, const RoadBoundary::Options& o) {
  for (const std::string& t : l.types)
    if (std::find(o.excluded_types.begin(), o.excluded_types.end(), t) != o.excluded_types.end()) return false;
  return l.left.size() >= 2 && l.right.size() >= 2;
}

/// Cells of a uniform grid whose CSR lists are filled in two passes (count, then place).
struct GridBuilder {
  std::vector<std::uint32_t> begin, index;
  void count(std::size_t cell) { ++begin[cell + 1]; }
  void prefix() {
    for (std::size_t c = 1; c < begin.size(); ++c) begin[c] += begin[c - 1];
    index.resize(begin.back());
  }
};

}  // namespace

std::size_t RoadBoundary::cell_of(long ix, long iy) const noexcept {
  return static_cast<std::size_t>(std::clamp(iy, 0L, ny_ - 1) * nx_ + std::clamp(ix, 0L, nx_ - 1));
}

template <class F>
void RoadBoundary::for_cells(Point2 lo, Point2 hi, F&& f) const {
  const auto ix0 = static_cast<long>(std::floor((lo.x - origin_.x) / options_.cell));
  const auto iy0 = static_cast<long>(std::floor((lo.y - origin_.y) / options_.cell));
  const auto ix1 = static_cast<long>(std::floor((hi.x - origin_.x) / options_.cell));
  const auto iy1 = static_cast<long>(std::floor((hi.y - origin_.y) / options_.cell));
  if (ix1 < 0 || iy1 < 0 || ix0 >= nx_ || iy0 >= ny_) return;  // outside the map
  for (long iy = std::max(iy0, 0L); iy <= std::min(iy1, ny_ - 1); ++iy)
    for (long ix = std::max(ix0, 0L); ix <= std::min(ix1, nx_ - 1); ++ix) f(cell_of(ix, iy));
}

RoadBoundary RoadBoundary::from_scenario(const Scenario& scenario) { return from_scenario(scenario, Options{}); }

RoadBoundary RoadBoundary::from_scenario(const Scenario& scenario, const Options& options) {
  require(std::isfinite(options.piece_length) && options.piece_length > 0.0 && std::isfinite(options.probe) &&
              options.probe > 0.0 && std::isfinite(options.cell) && options.cell > 0.0,
          "piece_length, probe and cell must be finite and > 0");
  RoadBoundary rb;
  rb.options_ = options;
  std::vector<const Lanelet*> lanelets;
  for (const Lanelet& l : scenario.lanelets) {
    if (!drivable(l, options)) continue;
    std::vector<Point2> poly(l.left.begin(), l.left.end());
    poly.insert(poly.end(), l.right.rbegin(), l.right.rend());
    Point2 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    Point2 hi{-lo.x, -lo.y};
    for (const Point2& p : poly) lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)}, hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
    rb.polygons_.push_back(std::move(poly));
    rb.poly_lo_.push_back(lo), rb.poly_hi_.push_back(hi);
    lanelets.push_back(&l);
  }
  require(!rb.polygons_.empty(), "the scenario has no drivable lanelet");
  // Grid over all polygons, one cell of margin; cells grow where the map is huge (at most ~1M cells).
  Point2 lo = rb.poly_lo_[0], hi = rb.poly_hi_[0];
  for (std::size_t k = 0; k < rb.polygons_.size(); ++k)
    lo = {std::min(lo.x, rb.poly_lo_[k].x), std::min(lo.y, rb.poly_lo_[k].y)},
    hi = {std::max(hi.x, rb.poly_hi_[k].x), std::max(hi.y, rb.poly_hi_[k].y)};
  while ((hi.x - lo.x) / rb.options_.cell * (hi.y - lo.y) / rb.options_.cell > 1e6) rb.options_.cell *= 2.0;
  rb.origin_ = {lo.x - rb.options_.cell, lo.y - rb.options_.cell};
  rb.nx_ = static_cast<long>(std::ceil((hi.x - rb.origin_.x) / rb.options_.cell)) + 1;
  rb.ny_ = static_cast<long>(std::ceil((hi.y - rb.origin_.y) / rb.options_.cell)) + 1;
  const std::size_t cells = static_cast<std::size_t>(rb.nx_ * rb.ny_);
  {
    GridBuilder g;
    g.begin.assign(cells + 1, 0);
    for (std::size_t k = 0; k < rb.polygons_.size(); ++k) rb.for_cells(rb.poly_lo_[k], rb.poly_hi_[k], [&](std::size_t c) { g.count(c); });
    g.prefix();
    std::vector<std::uint32_t> fill(g.begin.begin(), g.begin.end() - 1);
    for (std::size_t k = 0; k < rb.polygons_.size(); ++k)
      rb.for_cells(rb.poly_lo_[k], rb.poly_hi_[k], [&](std::size_t c) { g.index[fill[c]++] = static_cast<std::uint32_t>(k); });
    rb.poly_begin_ = std::move(g.begin), rb.poly_index_ = std::move(g.index);
  }
  // Edge pieces: a bound piece is road edge when the point just outside it lies in no other drivable lanelet.
  auto inside_other = [&](Point2 p, std::size_t self) {
    bool found = false;
    rb.for_cells(p, p, [&](std::size_t c) {
      for (std::uint32_t i = rb.poly_begin_[c]; i < rb.poly_begin_[c + 1] && !found; ++i) {
        const std::uint32_t k = rb.poly_index_[i];
        if (k == self || p.x < rb.poly_lo_[k].x || p.x > rb.poly_hi_[k].x || p.y < rb.poly_lo_[k].y || p.y > rb.poly_hi_[k].y) continue;
        found = point_in_polygon(p, rb.polygons_[k]);
      }
    });
    return found;
  };
  for (std::size_t k = 0; k < lanelets.size(); ++k) {
    for (int side = 0; side < 2; ++side) {
      const std::vector<Point2>& bound = side == 0 ? lanelets[k]->left : lanelets[k]->right;
      const double outward = side == 0 ? 1.0 : -1.0;  // left bound: outside is to the left of the driving direction
      for (std::size_t j = 0; j + 1 < bound.size(); ++j) {
        const Point2 a = bound[j], b = bound[j + 1];
        const double len = std::hypot(b.x - a.x, b.y - a.y);
        if (!(len > 1e-9)) continue;
        const double nx = -(b.y - a.y) / len * outward, ny = (b.x - a.x) / len * outward;
        const auto pieces = static_cast<std::size_t>(std::ceil(len / options.piece_length));
        std::optional<Point2> run;  // start of the current run of edge pieces
        for (std::size_t q = 0; q <= pieces; ++q) {
          bool edge = false;
          if (q < pieces) {
            const double t = (static_cast<double>(q) + 0.5) / static_cast<double>(pieces);
            const Point2 m{a.x + t * (b.x - a.x) + options.probe * nx, a.y + t * (b.y - a.y) + options.probe * ny};
            edge = !inside_other(m, k);
          }
          const double t0 = static_cast<double>(q) / static_cast<double>(pieces);
          const Point2 p{a.x + t0 * (b.x - a.x), a.y + t0 * (b.y - a.y)};
          if (edge && !run) run = p;
          if (!edge && run) {
            rb.seg_a_.push_back(*run), rb.seg_b_.push_back(p);
            run.reset();
          }
        }
      }
    }
  }
  {
    GridBuilder g;
    g.begin.assign(cells + 1, 0);
    auto seg_bounds = [&](std::size_t s, Point2& l, Point2& h) {
      l = {std::min(rb.seg_a_[s].x, rb.seg_b_[s].x), std::min(rb.seg_a_[s].y, rb.seg_b_[s].y)};
      h = {std::max(rb.seg_a_[s].x, rb.seg_b_[s].x), std::max(rb.seg_a_[s].y, rb.seg_b_[s].y)};
    };
    Point2 l, h;
    for (std::size_t s = 0; s < rb.seg_a_.size(); ++s) seg_bounds(s, l, h), rb.for_cells(l, h, [&](std::size_t c) { g.count(c); });
    g.prefix();
    std::vector<std::uint32_t> fill(g.begin.begin(), g.begin.end() - 1);
    for (std::size_t s = 0; s < rb.seg_a_.size(); ++s)
      seg_bounds(s, l, h), rb.for_cells(l, h, [&](std::size_t c) { g.index[fill[c]++] = static_cast<std::uint32_t>(s); });
    rb.seg_begin_ = std::move(g.begin), rb.seg_index_ = std::move(g.index);
  }
  return rb;
}

bool RoadBoundary::on_road(Point2 p) const {
  bool found = false;
  for_cells(p, p, [&](std::size_t c) {
    for (std::uint32_t i = poly_begin_[c]; i < poly_begin_[c + 1] && !found; ++i) {
      const std::uint32_t k = poly_index_[i];
      if (p.x < poly_lo_[k].x || p.x > poly_hi_[k].x || p.y < poly_lo_[k].y || p.y > poly_hi_[k].y) continue;
      found = point_in_polygon(p, polygons_[k]);
    }
  });
  return found;
}

bool RoadBoundary::interval_hits(const std::vector<RoundedConvex>& boxes, std::size_t i) const {
  // The sweep's bounds are those of its two boxes' vertices (the hull's vertices are some of them), grown by the
  // radius; the hull itself is built only when a boundary segment comes within them.
  const RoundedConvex& a0 = boxes[i];
  const RoundedConvex& a1 = boxes.size() == 1 ? boxes[0] : boxes[i + 1];
  const double radius = std::max(a0.radius, a1.radius);
  Point2 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  Point2 hi{-lo.x, -lo.y};
  for (const RoundedConvex* box : {&a0, &a1})
    for (const Point2& p : box->points())
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)}, hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  lo = {lo.x - radius, lo.y - radius}, hi = {hi.x + radius, hi.y + radius};
  std::optional<RoundedConvex> sweep;
  bool hit = false;
  for_cells(lo, hi, [&](std::size_t c) {
    for (std::uint32_t j = seg_begin_[c]; j < seg_begin_[c + 1] && !hit; ++j) {
      const std::uint32_t s = seg_index_[j];
      const Point2 a = seg_a_[s], b = seg_b_[s];
      // Apart from the sweep's bounds (its radius included): farther than the radius from its core, no
      // intersection; most of a cell's segments are, and this test costs a tenth of the exact one.
      if (std::max(a.x, b.x) < lo.x || std::min(a.x, b.x) > hi.x || std::max(a.y, b.y) < lo.y ||
          std::min(a.y, b.y) > hi.y)
        continue;
      if (!sweep) sweep = boxes.size() == 1 ? boxes[0] : swept(a0, a1);
      RoundedConvex seg;
      seg.n = 2, seg.v[0] = a, seg.v[1] = b;
      hit = intersects(*sweep, seg);
    }
  });
  return hit;
}

std::optional<std::size_t> RoadBoundary::first_violation(const PoseSequence& ego) const {
  const std::vector<RoundedConvex> boxes = ego_boxes(ego);
  if (boxes.empty()) return std::nullopt;
  if (!on_road({ego.x[0], ego.y[0]})) return 0;
  const std::size_t intervals = boxes.size() > 1 ? boxes.size() - 1 : 1;
  for (std::size_t i = 0; i < intervals; ++i)
    if (interval_hits(boxes, i)) return i;
  return std::nullopt;
}

bool RoadBoundary::leaves_road(const PoseSequence& ego, std::size_t* hint) const {
  const std::vector<RoundedConvex> boxes = ego_boxes(ego);
  if (boxes.empty()) return false;
  if (!on_road({ego.x[0], ego.y[0]})) return true;
  const std::size_t intervals = boxes.size() > 1 ? boxes.size() - 1 : 1;
  const std::size_t first = hint != nullptr && *hint < intervals ? *hint : intervals;
  if (first < intervals && interval_hits(boxes, first)) return true;
  for (std::size_t i = intervals; i-- > 0;)
    if (i != first && interval_hits(boxes, i)) {
      if (hint != nullptr) *hint = i;
      return true;
    }
  return false;
}

std::vector<std::pair<Point2, Point2>> RoadBoundary::segments() const {
  std::vector<std::pair<Point2, Point2>> out;
  for (std::size_t s = 0; s < seg_a_.size(); ++s) out.push_back({seg_a_[s], seg_b_[s]});
  return out;
}

}  // namespace fastfrenet::planner
