#include "fastfrenet/frame/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "fastfrenet/kernels/errors.hpp"

namespace fastfrenet::planner {
namespace {

double cross(Point2 o, Point2 a, Point2 b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }

double segment_distance_sq(Point2 p, Point2 a, Point2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
  double t = len2 > 0.0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double ex = a.x + t * dx - p.x, ey = a.y + t * dy - p.y;
  return ex * ex + ey * ey;
}

void require_input(bool ok, const std::string& message) {
  if (!ok) throw InvalidInput(message);
}

/// Axes to test for a core: edge normals, plus the direction of a segment (two collinear segments are separated
/// only along it).
template <class F>
void for_each_axis(const RoundedConvex& p, F&& f) {
  if (p.n == 2) {
    const double dx = p.v[1].x - p.v[0].x, dy = p.v[1].y - p.v[0].y;
    f(-dy, dx);
    f(dx, dy);
    return;
  }
  for (std::size_t i = 0; p.n >= 3 && i < p.n; ++i) {
    const Point2 a = p.v[i], b = p.v[(i + 1) % p.n];
    f(-(b.y - a.y), b.x - a.x);
  }
}

/// Separating-axis test of the cores (radius ignored).
bool cores_intersect(const RoundedConvex& a, const RoundedConvex& b) {
  bool separated = false;
  auto test = [&](double ax, double ay) {
    if (separated || (ax == 0.0 && ay == 0.0)) return;
    double amin = std::numeric_limits<double>::infinity(), amax = -amin, bmin = amin, bmax = -amin;
    for (const Point2& p : a.points()) amin = std::min(amin, p.x * ax + p.y * ay), amax = std::max(amax, p.x * ax + p.y * ay);
    for (const Point2& p : b.points()) bmin = std::min(bmin, p.x * ax + p.y * ay), bmax = std::max(bmax, p.x * ax + p.y * ay);
    separated = amax < bmin || bmax < amin;
  };
  for_each_axis(a, test);
  for_each_axis(b, test);
  if (a.n == 1 && b.n == 1) test(b.v[0].x - a.v[0].x, b.v[0].y - a.v[0].y);
  return !separated;
}

/// Distance between disjoint cores: the smallest vertex-to-edge distance either way.
double core_distance(const RoundedConvex& a, const RoundedConvex& b) {
  double best = std::numeric_limits<double>::infinity();
  auto edges = [](const RoundedConvex& p, std::size_t i, Point2& s, Point2& e) {
    s = p.v[i];
    e = p.n >= 3 ? p.v[(i + 1) % p.n] : p.v[std::min<std::size_t>(i + 1, p.n - 1)];
  };
  const std::size_t ea = a.n >= 3 ? a.n : 1, eb = b.n >= 3 ? b.n : 1;
  for (std::size_t i = 0; i < ea; ++i) {
    Point2 s, e;
    edges(a, i, s, e);
    for (const Point2& p : b.points()) best = std::min(best, segment_distance_sq(p, s, e));
  }
  for (std::size_t i = 0; i < eb; ++i) {
    Point2 s, e;
    edges(b, i, s, e);
    for (const Point2& p : a.points()) best = std::min(best, segment_distance_sq(p, s, e));
  }
  return std::sqrt(best);
}

}  // namespace

void RoundedConvex::bounding_circle(Point2& centre, double& r) const noexcept {
  Point2 lo, hi;
  bounds(lo, hi);
  centre = {0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y)};
  double r2 = 0.0;
  for (const Point2& p : points()) r2 = std::max(r2, (p.x - centre.x) * (p.x - centre.x) + (p.y - centre.y) * (p.y - centre.y));
  r = std::sqrt(r2) + radius;
}

void RoundedConvex::bounds(Point2& lo, Point2& hi) const noexcept {
  lo = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  hi = {-lo.x, -lo.y};
  for (const Point2& p : points()) lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)}, hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  lo.x -= radius, lo.y -= radius, hi.x += radius, hi.y += radius;
}

RoundedConvex oriented_box(Point2 c, double ch, double sh, double hl, double hw) {
  RoundedConvex b;
  b.n = 4;
  const double lx = hl * ch, ly = hl * sh, wx = -hw * sh, wy = hw * ch;
  b.v[0] = {c.x - lx - wx, c.y - ly - wy};
  b.v[1] = {c.x + lx - wx, c.y + ly - wy};
  b.v[2] = {c.x + lx + wx, c.y + ly + wy};
  b.v[3] = {c.x - lx + wx, c.y - ly + wy};
  return b;
}

RoundedConvex convex_hull(std::span<const Point2> points, double radius) {
  std::array<Point2, 2 * RoundedConvex::kCapacity> p{};
  require_input(points.size() <= p.size(), "convex hull: too many points (" + std::to_string(points.size()) + ")");
  std::size_t m = points.size();
  std::copy(points.begin(), points.end(), p.begin());
  std::sort(p.begin(), p.begin() + m, [](Point2 a, Point2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  m = static_cast<std::size_t>(std::unique(p.begin(), p.begin() + m, [](Point2 a, Point2 b) { return a.x == b.x && a.y == b.y; }) - p.begin());
  RoundedConvex h;
  h.radius = radius;
  if (m <= 2) {
    h.n = static_cast<std::uint8_t>(m);
    std::copy(p.begin(), p.begin() + m, h.v.begin());
    return h;
  }
  std::array<Point2, 4 * RoundedConvex::kCapacity> out{};
  std::size_t k = 0;
  for (std::size_t i = 0; i < m; ++i) {  // lower hull
    while (k >= 2 && cross(out[k - 2], out[k - 1], p[i]) <= 0) --k;
    out[k++] = p[i];
  }
  for (std::size_t i = m - 1, t = k + 1; i-- > 0;) {  // upper hull
    while (k >= t && cross(out[k - 2], out[k - 1], p[i]) <= 0) --k;
    out[k++] = p[i];
  }
  --k;  // the last point repeats the first
  require_input(k <= RoundedConvex::kCapacity, "convex hull: more than 12 hull vertices");
  h.n = static_cast<std::uint8_t>(std::max<std::size_t>(k, 1));
  std::copy(out.begin(), out.begin() + h.n, h.v.begin());
  return h;
}

RoundedConvex swept(const RoundedConvex& a, const RoundedConvex& b) {
  std::array<Point2, 2 * RoundedConvex::kCapacity> p{};
  std::size_t m = 0;
  for (const Point2& q : a.points()) p[m++] = q;
  for (const Point2& q : b.points()) p[m++] = q;
  return convex_hull(std::span<const Point2>(p.data(), m), std::max(a.radius, b.radius));
}

bool intersects(const RoundedConvex& a, const RoundedConvex& b) {
  if (a.n == 0 || b.n == 0) return false;
  if (cores_intersect(a, b)) return true;
  const double r = a.radius + b.radius;
  return r > 0.0 && core_distance(a, b) <= r;
}

double distance(const RoundedConvex& a, const RoundedConvex& b) {
  if (cores_intersect(a, b)) return 0.0;
  return std::max(0.0, core_distance(a, b) - a.radius - b.radius);
}

std::vector<std::array<Point2, 3>> triangulate(std::span<const Point2> polygon) {
  std::vector<Point2> p;
  for (const Point2& q : polygon)
    if (p.empty() || std::hypot(q.x - p.back().x, q.y - p.back().y) > 1e-12) p.push_back(q);
  while (p.size() > 1 && std::hypot(p.front().x - p.back().x, p.front().y - p.back().y) <= 1e-12) p.pop_back();
  require_input(p.size() >= 3, "triangulate: a polygon needs at least 3 distinct vertices, got " + std::to_string(p.size()));
  double area = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) area += cross({0, 0}, p[i], p[(i + 1) % p.size()]);
  if (area < 0.0) std::reverse(p.begin(), p.end());  // counter-clockwise
  std::vector<std::array<Point2, 3>> out;
  std::vector<std::size_t> idx(p.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::size_t guard = 0;
  while (idx.size() > 3) {
    bool clipped = false;
    for (std::size_t i = 0; i < idx.size() && !clipped; ++i) {
      const Point2 a = p[idx[(i + idx.size() - 1) % idx.size()]], b = p[idx[i]], c = p[idx[(i + 1) % idx.size()]];
      if (cross(a, b, c) <= 1e-15) continue;  // reflex or degenerate corner
      bool empty = true;
      for (std::size_t j = 0; j < idx.size() && empty; ++j) {
        const Point2 q = p[idx[j]];
        if ((q.x == a.x && q.y == a.y) || (q.x == b.x && q.y == b.y) || (q.x == c.x && q.y == c.y)) continue;
        empty = !(cross(a, b, q) >= 0 && cross(b, c, q) >= 0 && cross(c, a, q) >= 0);
      }
      if (!empty) continue;
      out.push_back({a, b, c});
      idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
    }
    if (!clipped) {  // only collinear corners left, or not a simple polygon
      bool collinear_dropped = false;
      for (std::size_t i = 0; i < idx.size() && !collinear_dropped; ++i) {
        const Point2 a = p[idx[(i + idx.size() - 1) % idx.size()]], b = p[idx[i]], c = p[idx[(i + 1) % idx.size()]];
        if (std::abs(cross(a, b, c)) <= 1e-12) idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(i)), collinear_dropped = true;
      }
      require_input(collinear_dropped && ++guard < p.size(), "triangulate: the polygon is not simple (no ear found)");
    }
  }
  if (idx.size() == 3 && std::abs(cross(p[idx[0]], p[idx[1]], p[idx[2]])) > 1e-15) out.push_back({p[idx[0]], p[idx[1]], p[idx[2]]});
  return out;
}

bool point_in_polygon(Point2 q, std::span<const Point2> poly) {
  bool inside = false;
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Point2 a = poly[i], b = poly[j];
    if (segment_distance_sq(q, a, b) <= 1e-18) return true;  // on the boundary
    if ((a.y > q.y) != (b.y > q.y) && q.x < (b.x - a.x) * (q.y - a.y) / (b.y - a.y) + a.x) inside = !inside;
  }
  return inside;
}

}  // namespace fastfrenet::planner
