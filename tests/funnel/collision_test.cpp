// Geometry and the continuous collision check: hand-built scenes, and random cases against an independent
// brute-force polygon intersection at 10x finer time resolution.

#include "fastfrenet/funnel/collision.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "fastfrenet/kernels/errors.hpp"
#include "fixtures/shared_scenarios.hpp"

namespace ff = fastfrenet;
using ff::planner::Point2;
using ff::planner::RoundedConvex;

namespace {

RoundedConvex box(double x, double y, double heading, double hl, double hw) {
  return ff::planner::oriented_box({x, y}, std::cos(heading), std::sin(heading), hl, hw);
}

TEST(Geometry, IntersectionOfBoxesSegmentsAndCircles) {
  using ff::planner::intersects;
  EXPECT_TRUE(intersects(box(0, 0, 0, 2, 1), box(3.9, 0, 0, 2, 1)));
  EXPECT_TRUE(intersects(box(0, 0, 0, 2, 1), box(4.0, 0, 0, 2, 1)));  // touching
  EXPECT_FALSE(intersects(box(0, 0, 0, 2, 1), box(4.01, 0, 0, 2, 1)));
  EXPECT_FALSE(intersects(box(0, 0, 0, 2, 1), box(3.3, 3.3, std::numbers::pi / 4, 2, 1)));  // corner gap
  RoundedConvex s1, s2;  // collinear segments
  s1.n = s2.n = 2;
  s1.v[0] = {0, 0}, s1.v[1] = {1, 0}, s2.v[0] = {2, 0}, s2.v[1] = {3, 0};
  EXPECT_FALSE(intersects(s1, s2));
  s2.v[0] = {0.5, 0};
  EXPECT_TRUE(intersects(s1, s2));
  RoundedConvex c;  // circle of radius 1 at (3.5, 0) against a box reaching x = 2
  c.n = 1, c.v[0] = {3.5, 0}, c.radius = 1.0;
  EXPECT_FALSE(intersects(box(0, 0, 0, 2, 1), c));
  c.v[0] = {2.9, 0};
  EXPECT_TRUE(intersects(box(0, 0, 0, 2, 1), c));
  c.v[0] = {2.8, 1.8};  // near the corner (2, 1): distance 1.13
  EXPECT_FALSE(intersects(box(0, 0, 0, 2, 1), c));
  EXPECT_NEAR(ff::planner::distance(box(0, 0, 0, 2, 1), c), std::hypot(0.8, 0.8) - 1.0, 1e-12);
}

TEST(Geometry, TriangulationCoversTheArea) {
  const std::vector<Point2> l_shape{{0, 0}, {4, 0}, {4, 1}, {1, 1}, {1, 3}, {0, 3}, {0, 0}};
  const auto tris = ff::planner::triangulate(l_shape);
  double area = 0.0;
  for (const auto& t : tris)
    area += 0.5 * std::abs((t[1].x - t[0].x) * (t[2].y - t[0].y) - (t[1].y - t[0].y) * (t[2].x - t[0].x));
  EXPECT_NEAR(area, 6.0, 1e-12);
  EXPECT_TRUE(ff::planner::point_in_polygon({0.5, 2.5}, l_shape));
  EXPECT_FALSE(ff::planner::point_in_polygon({2.0, 2.0}, l_shape));
  const std::vector<Point2> degenerate{{0, 0}, {1, 1}, {0, 0}};
  EXPECT_THROW(ff::planner::triangulate(degenerate), ff::InvalidInput);
}

/// An ego trajectory along x at constant speed and heading.
struct Straight {
  std::vector<double> x, y, heading;
  Straight(double x0, double y0, double vx, double vy, std::size_t n, double dt) {
    for (std::size_t i = 0; i < n; ++i) {
      x.push_back(x0 + vx * dt * static_cast<double>(i));
      y.push_back(y0 + vy * dt * static_cast<double>(i));
      heading.push_back(std::atan2(vy, vx));
    }
  }
  ff::planner::PoseSequence poses(double hl = 2.25, double hw = 0.9) const { return {x, y, heading, hl, hw}; }
};

/// An obstacle box moving linearly, per step.
std::vector<std::vector<RoundedConvex>> moving_box(double x0, double y0, double vx, double vy, double heading,
                                                   std::size_t n, double dt, double hl = 2.25, double hw = 0.9) {
  std::vector<std::vector<RoundedConvex>> out(n);
  for (std::size_t i = 0; i < n; ++i)
    out[i] = {box(x0 + vx * dt * static_cast<double>(i), y0 + vy * dt * static_cast<double>(i), heading, hl, hw)};
  return out;
}

TEST(CollisionChecker, HandBuiltScenes) {
  const std::size_t n = 31;
  const double dt = 0.1;
  const Straight ego(0, 0, 15, 0, n, dt);
  {  // head-on: closing at 25 m/s from 40 m; the boxes (4.5 m long) touch after 35.5 m, at t = 1.42 s
    ff::planner::CollisionChecker c(n);
    c.add_obstacle(7, moving_box(40, 0, -10, 0, std::numbers::pi, n, dt));
    c.finalize();
    const auto hit = c.first_collision(ego.poses());
    ASSERT_TRUE(hit.has_value());
    EXPECT_EQ(hit->obstacle, 7);
    EXPECT_EQ(hit->interval, 14u);
  }
  {  // crossing paths at different times: the crosser passes x = 20 at t = 0.3 s, the ego arrives at 1.3 s
    ff::planner::CollisionChecker c(n);
    c.add_obstacle(1, moving_box(20, -10, 0, 30, std::numbers::pi / 2, n, dt));
    c.finalize();
    EXPECT_FALSE(c.first_collision(ego.poses()).has_value());
  }
  {  // passing close without touching: 0.2 m lateral gap
    ff::planner::CollisionChecker c(n);
    c.add_obstacle(2, moving_box(30, 2.0, 0, 0, 0, n, dt));
    c.finalize();
    EXPECT_FALSE(c.first_collision(ego.poses()).has_value());
    ff::planner::CollisionChecker closer(n);
    closer.add_obstacle(2, moving_box(30, 1.75, 0, 0, 0, n, dt));
    closer.finalize();
    EXPECT_TRUE(closer.first_collision(ego.poses()).has_value());
  }
  {  // a thin static wall crossed between two steps at 50 m/s: the discrete check misses it, the swept one not
    const Straight fast(0, 0, 50, 0, n, dt);  // centres at x = 5 k; the box spans x +- 2.25
    ff::planner::CollisionChecker c(n);
    c.add_obstacle(3, moving_box(17.5, 0, 0, 0, 0, n, dt, 0.02, 3.0));  // x in [17.48, 17.52]
    c.finalize();
    bool discrete = false;
    for (std::size_t i = 0; i < n; ++i)
      discrete = discrete || ff::planner::intersects(box(fast.x[i], 0, 0, 2.25, 0.9), box(17.5, 0, 0, 0.02, 3.0));
    EXPECT_FALSE(discrete) << "the scene must fall between two steps";
    const auto hit = c.first_collision(fast.poses());
    ASSERT_TRUE(hit.has_value());
    EXPECT_EQ(hit->interval, 3u);  // between x = 15 and x = 20
  }
}

TEST(CollisionChecker, CollidesIsWhetherThereIsAFirstCollision) {
  // collides tests the hinted interval first (a search carries it from candidate to candidate): the same verdict
  // as first_collision for egos at many speeds and lateral offsets against a head-on car and a parked one, from
  // interval 0 and 1, with the hint carried (and stale or out of range).
  const std::size_t n = 31;
  const double dt = 0.1;
  ff::planner::CollisionChecker c(n);
  c.add_obstacle(7, moving_box(40, 0, -10, 0, std::numbers::pi, n, dt));
  c.add_obstacle(8, moving_box(25, 3.5, 0, 0, 0, n, dt));
  c.finalize();
  std::size_t hint = 1000, hits = 0, misses = 0;
  for (double vx = 0.0; vx <= 30.0; vx += 2.5)
    for (double y0 = -4.0; y0 <= 6.0; y0 += 0.5)
      for (const std::size_t first : {std::size_t{0}, std::size_t{1}}) {
        const Straight ego(0, y0, vx, 0.1 * y0, n, dt);
        const bool want = c.first_collision(ego.poses(), first).has_value();
        ASSERT_EQ(c.collides(ego.poses(), first, &hint), want) << vx << " " << y0 << " from " << first;
        ASSERT_EQ(c.collides(ego.poses(), first, nullptr), want);
        ++(want ? hits : misses);
      }
  EXPECT_GT(hits, 50u);
  EXPECT_GT(misses, 50u);
}

TEST(CollisionChecker, RejectsBadInput) {
  ff::planner::CollisionChecker c(5);
  EXPECT_THROW(c.add_obstacle(1, moving_box(0, 0, 0, 0, 0, 4, 0.1)), ff::InvalidInput);
  const Straight ego(0, 0, 10, 0, 5, 0.1);
  EXPECT_THROW(c.first_collision(ego.poses()), ff::InvalidInput);  // not finalized
  c.finalize();
  const Straight longer(0, 0, 10, 0, 6, 0.1);
  EXPECT_THROW(c.first_collision(longer.poses()), ff::InvalidInput);
  Straight bad(0, 0, 10, 0, 5, 0.1);
  bad.x[2] = std::nan("");
  EXPECT_THROW(c.first_collision(bad.poses()), ff::InvalidInput);
  EXPECT_THROW(ff::planner::CollisionChecker(0), ff::InvalidInput);
}

// ---- independent brute force: polygon intersection by edge crossings and containment
bool polygons_overlap(const RoundedConvex& a, const RoundedConvex& b) {
  auto orient = [](Point2 p, Point2 q, Point2 r) { return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x); };
  for (std::size_t i = 0; i < a.n; ++i)
    for (std::size_t j = 0; j < b.n; ++j) {
      const Point2 p1 = a.v[i], p2 = a.v[(i + 1) % a.n], q1 = b.v[j], q2 = b.v[(j + 1) % b.n];
      const double o1 = orient(p1, p2, q1), o2 = orient(p1, p2, q2), o3 = orient(q1, q2, p1), o4 = orient(q1, q2, p2);
      if (((o1 >= 0) != (o2 >= 0)) && ((o3 >= 0) != (o4 >= 0))) return true;
    }
  auto inside = [&](Point2 p, const RoundedConvex& poly) {
    for (std::size_t i = 0; i < poly.n; ++i)
      if (orient(poly.v[i], poly.v[(i + 1) % poly.n], p) < 0) return false;
    return true;
  };
  return inside(a.v[0], b) || inside(b.v[0], a);
}

TEST(CollisionChecker, AgreesWithBruteForceAtTenTimesFinerTime) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::size_t n = 31;
  const double dt = 0.1;
  int hits = 0, exact_interval = 0;
  for (int trial = 0; trial < 300; ++trial) {
    // Ego: a gentle arc; obstacle: a box moving linearly with a random heading and speed.
    const double v = 8 + 6 * u(rng), yaw_rate = 0.2 * u(rng);
    std::vector<double> ex, ey, eh;
    double x = 0, y = 0, th = 0.1 * u(rng);
    for (std::size_t i = 0; i < n; ++i) {
      ex.push_back(x), ey.push_back(y), eh.push_back(th);
      x += v * dt * std::cos(th + 0.5 * yaw_rate * dt), y += v * dt * std::sin(th + 0.5 * yaw_rate * dt);
      th += yaw_rate * dt;
    }
    const double ox = 20 + 15 * u(rng), oy = 8 * u(rng), oh = std::numbers::pi * u(rng), ov = 8 * u(rng);
    const auto obstacle = moving_box(ox, oy, ov * std::cos(oh), ov * std::sin(oh), oh, n, dt);
    ff::planner::CollisionChecker c(n);
    c.add_obstacle(1, obstacle);
    c.finalize();
    const auto hit = c.first_collision({ex, ey, eh, 2.25, 0.9});
    // Brute force: poses interpolated at dt / 10, boxes intersected with the independent test above.
    std::optional<std::size_t> fine;
    for (std::size_t i = 0; i + 1 < n && !fine; ++i)
      for (int k = 0; k <= 10 && !fine; ++k) {
        const double f = k / 10.0;
        const RoundedConvex e = box(ex[i] + f * (ex[i + 1] - ex[i]), ey[i] + f * (ey[i + 1] - ey[i]),
                                    eh[i] + f * (eh[i + 1] - eh[i]), 2.25, 0.9);
        const double t = (static_cast<double>(i) + f) * dt;
        const RoundedConvex o = box(ox + ov * std::cos(oh) * t, oy + ov * std::sin(oh) * t, oh, 2.25, 0.9);
        if (polygons_overlap(e, o)) fine = i;
      }
    if (fine) {
      ++hits;
      ASSERT_TRUE(hit.has_value()) << "trial " << trial << ": the brute force collides in interval " << *fine;
      EXPECT_LE(hit->interval, *fine) << "trial " << trial;
      exact_interval += hit->interval == *fine;
    }
    if (hit && (!fine || hit->interval < *fine)) {
      // Reported earlier than the brute force: only allowed where the sweeps overlap at different times, i.e.
      // the boxes come within the distance both move in that interval.
      const std::size_t i = hit->interval;
      const double moved = std::hypot(ex[i + 1] - ex[i], ey[i + 1] - ey[i]) + std::abs(ov) * dt;
      double closest = 1e9;
      for (int k = 0; k <= 10; ++k) {
        const double f = k / 10.0, t = (static_cast<double>(i) + f) * dt;
        const RoundedConvex e = box(ex[i] + f * (ex[i + 1] - ex[i]), ey[i] + f * (ey[i + 1] - ey[i]), eh[i], 2.25, 0.9);
        const RoundedConvex o = box(ox + ov * std::cos(oh) * t, oy + ov * std::sin(oh) * t, oh, 2.25, 0.9);
        closest = std::min(closest, ff::planner::distance(e, o));
      }
      EXPECT_LE(closest, moved + 1e-9) << "trial " << trial;
    }
  }
  EXPECT_GT(hits, 40) << "the random scenes should collide often";
  EXPECT_GT(exact_interval, hits * 9 / 10) << "and the swept check should mostly name the same interval";
}

}  // namespace

namespace {

/// The checker built through an OccupancyCache must be the one built directly: same disks (what the screen sees)
/// and the same exact answers (first collision) for poses near the obstacles; so must one checker reused across
/// the steps (assign_from_scenario, as the closed loop keeps it).
std::size_t expect_same_checkers(const ff::planner::Scenario& s, const std::string& name) {
  std::size_t hits = 0;
  ff::planner::OccupancyCache cache(s);
  std::mt19937 rng(3);
  const std::size_t steps = 31;
  ff::planner::CollisionChecker reused(steps);
  // Forward in steps as a closed loop goes, then a jump back (the cache grows in front).
  for (int first : {0, 1, 2, 7, 3, 40, 0}) {
    SCOPED_TRACE(name + " from step " + std::to_string(first));
    const auto direct = ff::planner::CollisionChecker::from_scenario(s, first, steps);
    const auto cached = ff::planner::CollisionChecker::from_scenario(s, first, steps, {}, cache);
    reused.assign_from_scenario(s, first, {}, cache);
    const ff::planner::CollisionChecker* others[] = {&cached, &reused};
    for (const ff::planner::CollisionChecker* other : others) {
      SCOPED_TRACE(other == &cached ? "cached" : "reused");
      EXPECT_EQ(direct.obstacle_count(), other->obstacle_count());
      EXPECT_EQ(direct.piece_count(), other->piece_count());
      const auto& a = direct.screen_disks();
      const auto& b = other->screen_disks();
      EXPECT_EQ(a.owners, b.owners);
      EXPECT_EQ(a.outer_begin, b.outer_begin);
      EXPECT_EQ(a.inner_begin, b.inner_begin);
      EXPECT_EQ(a.outer_x, b.outer_x);
      EXPECT_EQ(a.outer_r, b.outer_r);
      EXPECT_EQ(a.inner_x, b.inner_x);
      EXPECT_EQ(a.inner_y, b.inner_y);
      EXPECT_EQ(a.inner_r, b.inner_r);
      EXPECT_EQ(a.inner_owner, b.inner_owner);
      EXPECT_EQ(a.outer_owner, b.outer_owner);
      EXPECT_EQ(a.inner_prev, b.inner_prev);  // the disks' pieces tagged alike on both paths
    }
    // Straight drives through the disks' region.
    const auto& a = direct.screen_disks();
    if (a.outer_x.empty()) continue;
    std::uniform_int_distribution<std::size_t> pick(0, a.outer_x.size() - 1);
    std::uniform_real_distribution<double> angle(-3.14159, 3.14159);
    for (int trial = 0; trial < 40; ++trial) {
      const std::size_t k = pick(rng);
      const double th = angle(rng), v = 8.0;
      std::vector<double> x(steps), y(steps), h(steps, th);
      for (std::size_t i = 0; i < steps; ++i) {
        const double t = (static_cast<double>(i) - 15.0) * 0.1;
        x[i] = a.outer_x[k] + v * t * std::cos(th), y[i] = a.outer_y[k] + v * t * std::sin(th);
      }
      const ff::planner::PoseSequence pose{x, y, h, 2.25, 0.9};
      const auto ha = direct.first_collision(pose), hb = cached.first_collision(pose), hc = reused.first_collision(pose);
      EXPECT_EQ(ha.has_value(), hb.has_value());
      EXPECT_EQ(ha.has_value(), hc.has_value());
      if (ha && hb && hc) {
        ++hits;
        EXPECT_EQ(ha->interval, hb->interval);
        EXPECT_EQ(ha->obstacle, hb->obstacle);
        EXPECT_EQ(ha->interval, hc->interval);
        EXPECT_EQ(ha->obstacle, hc->obstacle);
      }
    }
  }
  return hits;
}

}  // namespace

TEST(OccupancyCache, BuildsTheSameCheckerOnTheProjectScenarios) {
  for (const char* file : {"ZAM_FastFrenetTest-1_1_T-1.xml", "ZAM_Overtaking-1_1_T-1.xml", "ZAM_OvertakingOncoming-1_1_T-1.xml"}) {
    const auto s = ff::planner::read_commonroad_file(std::string(FASTFRENET_SOURCE_DIR) + "/data/scenarios/" + file);
    expect_same_checkers(s, file);
  }
}

TEST(OccupancyCache, BuildsTheSameCheckerOnEverySharedScenario) {
  if (!ff::test::have_shared_scenarios()) GTEST_SKIP() << "no shared scenarios at " << FASTFRENET_SHARED_SCENARIOS;
  std::size_t with_obstacles = 0, hits = 0;
  ff::test::for_each_shared_scenario([&](const std::string& name, const ff::planner::Scenario& s) {
    with_obstacles += s.obstacles.empty() ? 0 : 1;
    hits += expect_same_checkers(s, name);
  });
  EXPECT_GT(with_obstacles, 200u);
  EXPECT_GT(hits, 1000u) << "the test drives should hit obstacles often";
}
