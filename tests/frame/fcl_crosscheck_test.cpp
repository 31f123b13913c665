// The exact narrow phase of the collision check (separating axes, frame/geometry.cpp) against FCL 0.7's GJK on
// random pairs of boxes and swept boxes (hulls of two boxes), extruded to prisms. Built when FCL is found.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <fcl/narrowphase/collision.h>

#include "fastfrenet/frame/geometry.hpp"

namespace ff = fastfrenet;
using ff::planner::RoundedConvex;

namespace {

/// A 2-D convex polygon (counter-clockwise) as an FCL prism of height 1 around z = 0.
std::shared_ptr<fcl::Convexd> prism(const RoundedConvex& p) {
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
  for (std::size_t i = 0; i < p.n; ++i) vertices->emplace_back(p.v[i].x, p.v[i].y, -0.5);
  for (std::size_t i = 0; i < p.n; ++i) vertices->emplace_back(p.v[i].x, p.v[i].y, 0.5);
  auto faces = std::make_shared<std::vector<int>>();
  const int n = p.n;
  faces->push_back(n);  // bottom, seen from below: clockwise from above
  for (int i = n - 1; i >= 0; --i) faces->push_back(i);
  faces->push_back(n);  // top
  for (int i = 0; i < n; ++i) faces->push_back(n + i);
  for (int i = 0; i < n; ++i) {  // sides
    const int j = (i + 1) % n;
    faces->insert(faces->end(), {4, i, j, n + j, n + i});
  }
  return std::make_shared<fcl::Convexd>(vertices, n + 2, faces);
}

bool fcl_intersects(const RoundedConvex& a, const RoundedConvex& b) {
  const fcl::CollisionObjectd oa(prism(a), fcl::Transform3d::Identity());
  const fcl::CollisionObjectd ob(prism(b), fcl::Transform3d::Identity());
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(&oa, &ob, request, result);
  return result.isCollision();
}

/// The polygon scaled about its vertex centroid (to tell clear answers from touching ones).
RoundedConvex scaled(const RoundedConvex& p, double f) {
  ff::planner::Point2 c{};
  for (const auto& q : p.points()) c.x += q.x / p.n, c.y += q.y / p.n;
  RoundedConvex s = p;
  for (std::size_t i = 0; i < p.n; ++i) s.v[i] = {c.x + f * (p.v[i].x - c.x), c.y + f * (p.v[i].y - c.y)};
  return s;
}

TEST(FclCrossCheck, SeparatingAxesAgreeWithFclGjk) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> pos(-4.0, 4.0), ang(-3.14159, 3.14159), size(0.3, 2.5), step(-1.5, 1.5);
  auto random_box = [&] {
    return ff::planner::oriented_box({pos(rng), pos(rng)}, 1.0, 0.0, size(rng), size(rng));
  };
  auto rotated_box = [&] {
    const double h = ang(rng);
    return ff::planner::oriented_box({pos(rng), pos(rng)}, std::cos(h), std::sin(h), size(rng), 0.5 * size(rng));
  };
  int compared = 0, colliding = 0;
  for (int k = 0; k < 3000; ++k) {
    RoundedConvex a = rotated_box(), b = k % 2 ? rotated_box() : random_box();
    if (k % 3 == 0) {  // a swept box: the hull of two poses
      const double h = ang(rng);
      RoundedConvex a2 = ff::planner::oriented_box({a.v[0].x + step(rng), a.v[0].y + step(rng)}, std::cos(h),
                                                   std::sin(h), 2.25, 0.9);
      a = ff::planner::swept(a, a2);
    }
    const bool ours = ff::planner::intersects(a, b);
    // Skip the touching cases, where both answers are right within rounding.
    if (ours != ff::planner::intersects(scaled(a, 0.999), b) || ours != ff::planner::intersects(scaled(a, 1.001), b))
      continue;
    ++compared;
    colliding += ours;
    EXPECT_EQ(ours, fcl_intersects(a, b)) << "case " << k;
  }
  EXPECT_GT(compared, 2900);
  EXPECT_GT(colliding, 300);
  EXPECT_LT(colliding, compared - 300);
}

}  // namespace
