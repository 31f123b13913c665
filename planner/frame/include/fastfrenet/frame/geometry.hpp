#pragma once
/// \file
/// 2-D geometry of the collision and road-boundary checks: rounded convex polygons (a convex polygon grown by a
/// radius, which covers boxes, triangles, circles, capsules and swept boxes alike), their exact intersection test
/// (separating axes, then the distance between the cores against the radii), convex hulls, and triangulation of
/// simple polygons. Fixed-capacity storage: no allocation per query.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "fastfrenet/frame/reference_path.hpp"

namespace fastfrenet::planner {

/// A convex polygon (counter-clockwise, at most kCapacity vertices; 1 vertex = a point, 2 = a segment) grown by
/// `radius` (the Minkowski sum with a disk). A box has radius 0, a circle one vertex, a swept circle two.
struct RoundedConvex {
  static constexpr std::size_t kCapacity = 12;
  std::array<Point2, kCapacity> v{};
  std::uint8_t n = 0;
  double radius = 0.0;

  std::span<const Point2> points() const noexcept { return {v.data(), n}; }
  /// Bounding circle (centre of the vertices' bounding box, radius covering every vertex plus `radius`).
  void bounding_circle(Point2& centre, double& r) const noexcept;
  /// Axis-aligned bounds including the radius.
  void bounds(Point2& lo, Point2& hi) const noexcept;
};

/// The oriented box centred at c with heading (cos, sin) and half sizes.
RoundedConvex oriented_box(Point2 c, double cos_heading, double sin_heading, double half_length, double half_width);
/// Convex hull of the points (Andrew's monotone chain; duplicates and collinear points dropped), as a rounded
/// convex with the given radius. More than kCapacity hull vertices throw InvalidInput (inputs here have <= 12).
RoundedConvex convex_hull(std::span<const Point2> points, double radius = 0.0);
/// The hull of two rounded convexes of equal radius: what one sweeps moving linearly from a to b (exact for
/// translation; for rotation, the arc a box's corner bulges out beyond the hull between two poses is not covered:
/// circumradius x (1 - cos(dpsi / 2)), 0.5 mm for a car turning at 0.4 rad/s over 0.1 s).
RoundedConvex swept(const RoundedConvex& a, const RoundedConvex& b);
/// True when the two shapes share a point (touching counts).
bool intersects(const RoundedConvex& a, const RoundedConvex& b);
/// Distance between the shapes (0 when they intersect).
double distance(const RoundedConvex& a, const RoundedConvex& b);

/// Triangles of a simple polygon (ear clipping; either orientation; consecutive duplicates and a repeated closing
/// vertex are ignored). Convex polygons come back as a fan. Throws InvalidInput for fewer than 3 distinct vertices
/// or a polygon with no ear (self-intersecting).
std::vector<std::array<Point2, 3>> triangulate(std::span<const Point2> polygon);
/// True when p lies inside or on the simple polygon (crossing number).
bool point_in_polygon(Point2 p, std::span<const Point2> polygon);

}  // namespace fastfrenet::planner
