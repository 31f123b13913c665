// The reference moved to where the ego's box fits the road (road_fit.hpp): a tight turn whose centre line the
// KS body's box cannot follow, a straight lane it leaves alone, and bad options.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "fastfrenet/frame/spline_fit.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/simulation/closed_loop.hpp"
#include "fastfrenet/simulation/road_fit.hpp"
#include "fixtures/road.hpp"

namespace ff = fastfrenet;
using ff::planner::Point2;

namespace {

/// One lanelet, `width` wide: 20 m straight along +x, a left quarter turn of centre-line radius r, 20 m along +y.
ff::planner::Scenario turn(double r, double width) {
  ff::planner::Scenario s;
  s.dt = 0.1;
  ff::planner::Lanelet l;
  l.id = 1;
  auto add = [&](Point2 c, double heading) {
    const double nx = -std::sin(heading), ny = std::cos(heading);
    l.center.push_back(c);
    l.left.push_back({c.x + 0.5 * width * nx, c.y + 0.5 * width * ny});
    l.right.push_back({c.x - 0.5 * width * nx, c.y - 0.5 * width * ny});
  };
  for (int i = 0; i < 20; ++i) add({-20.0 + i, 0.0}, 0.0);
  for (int i = 0; i <= 40; ++i) {
    const double a = 0.5 * std::numbers::pi * i / 40.0;
    add({r * std::sin(a), r - r * std::cos(a)}, a);
  }
  for (int i = 1; i <= 20; ++i) add({r, r + i}, 0.5 * std::numbers::pi);
  s.lanelets.push_back(l);
  return s;
}

ff::planner::RoadFitBox bmw_box() {
  const auto v = ff::planner::PlannerConfig::defaults().vehicle;
  return {.half_length = 0.5 * v.length + 0.02, .half_width = 0.5 * v.width + 0.02, .rear_axle_offset = v.b};
}

/// Knots of `path` where the box centred on it (body heading: course less the sideslip) meets the road edge.
std::size_t knots_off_road(const ff::planner::ReferencePath& path, const ff::planner::RoadBoundary& road,
                           const ff::planner::RoadFitBox& box) {
  std::size_t off = 0;
  for (std::size_t i = 0; i < path.knots(); ++i) {
    const double x = path.x()[i], y = path.y()[i];
    const double body = path.theta()[i] - std::asin(std::clamp(box.rear_axle_offset * path.kappa()[i], -1.0, 1.0));
    const ff::planner::PoseSequence pose{std::span(&x, 1), std::span(&y, 1), std::span(&body, 1), box.half_length,
                                         box.half_width};
    off += road.first_violation(pose).has_value();
  }
  return off;
}

TEST(RoadFit, MovesTheReferenceOfATightTurnToWhereTheBodyFits) {
  // 6 m radius, 2.8 m wide: the body's sideslip there is asin(b / 6) = 14 degrees.
  const auto s = turn(6.0, 2.8);
  const auto road = ff::planner::RoadBoundary::from_scenario(s);
  const auto fit = ff::planner::PlannerConfig::defaults().fit;
  const auto centre = ff::planner::fit_reference_path(s.lanelets[0].center, fit).path;
  const auto box = bmw_box();
  // The precondition: following the centre line, the body's front swings over the outer edge in the turn.
  const std::size_t before = knots_off_road(centre, road, box);
  ASSERT_GT(before, 5u);
  const auto r = ff::planner::fit_reference_to_road(centre, road, box, fit);
  EXPECT_GE(r.moved_knots, before);
  EXPECT_GE(r.rounds, 1u);
  EXPECT_EQ(r.unfit_knots, 0u);
  EXPECT_EQ(knots_off_road(r.path, road, box), 0u);
  EXPECT_GT(r.largest_shift, 0.1);
  EXPECT_LE(r.largest_shift, 1.0 * 4);  // max_shift per round
  // The move is towards the inside of the turn (the turn's centre is (0, 6)): the apex comes closer to it.
  auto nearest = [](const ff::planner::ReferencePath& p) {
    double best = 1e9;
    for (std::size_t i = 0; i < p.knots(); ++i) best = std::min(best, std::hypot(p.x()[i], p.y()[i] - 6.0));
    return best;
  };
  EXPECT_LT(nearest(r.path), nearest(centre) - 0.1);
  // Smooth: the moves add no curvature-rate spike (the centre line's own turn-in is 1/6 over the spline's blend).
  double worst_dkappa = 0.0, centre_dkappa = 0.0;
  for (double v : r.path.dkappa()) worst_dkappa = std::max(worst_dkappa, std::abs(v));
  for (double v : centre.dkappa()) centre_dkappa = std::max(centre_dkappa, std::abs(v));
  EXPECT_LT(worst_dkappa, 1.5 * centre_dkappa);
  // The path still runs from the lane's start to its end.
  EXPECT_NEAR(r.path.x().front(), -20.0, 0.3);
  EXPECT_NEAR(r.path.y().back(), 26.0, 0.3);
}

TEST(RoadFit, LeavesAStraightLaneAlone) {
  ff::planner::Scenario s;
  s.lanelets = ff::test::straight_lane(1, {0.0, 50.0, 100.0}, 0.0);
  const auto road = ff::planner::RoadBoundary::from_scenario(s);
  std::vector<Point2> line;
  for (int i = 0; i <= 100; i += 5) line.push_back({static_cast<double>(i), 1.75});
  const auto fit = ff::planner::PlannerConfig::defaults().fit;
  const auto centre = ff::planner::fit_reference_path(line, fit).path;
  const auto r = ff::planner::fit_reference_to_road(centre, road, bmw_box(), fit);
  EXPECT_EQ(r.moved_knots, 0u);
  EXPECT_EQ(r.rounds, 0u);
  EXPECT_EQ(r.unfit_knots, 0u);
  ASSERT_EQ(r.path.knots(), centre.knots());
  EXPECT_EQ(r.path.y(), centre.y());
}

TEST(RoadFit, ALaneNarrowerThanTheCarIsReportedNotMoved) {
  ff::planner::Scenario s;
  ff::planner::Lanelet l;
  l.id = 1;
  l.right = {{0.0, 0.0}, {60.0, 0.0}}, l.left = {{0.0, 1.4}, {60.0, 1.4}}, l.center = {{0.0, 0.7}, {60.0, 0.7}};
  s.lanelets.push_back(l);
  const auto road = ff::planner::RoadBoundary::from_scenario(s);
  const auto fit = ff::planner::PlannerConfig::defaults().fit;
  const auto centre = ff::planner::fit_reference_path(l.center, fit).path;
  const auto r = ff::planner::fit_reference_to_road(centre, road, bmw_box(), fit);
  EXPECT_EQ(r.unfit_knots, centre.knots());
  EXPECT_EQ(r.rounds, 0u);  // nothing fits anywhere: nothing to move towards
  EXPECT_EQ(r.path.y(), centre.y());
}

TEST(RoadFit, RejectsBadOptions) {
  const auto s = turn(7.0, 3.0);
  const auto road = ff::planner::RoadBoundary::from_scenario(s);
  const auto fit = ff::planner::PlannerConfig::defaults().fit;
  const auto centre = ff::planner::fit_reference_path(s.lanelets[0].center, fit).path;
  for (auto bad : {ff::planner::RoadFitOptions{.clearance = -0.1}, ff::planner::RoadFitOptions{.max_shift = 0.0},
                   ff::planner::RoadFitOptions{.step = 0.0}, ff::planner::RoadFitOptions{.smoothing = NAN},
                   ff::planner::RoadFitOptions{.iterations = -1}})
    EXPECT_THROW(ff::planner::fit_reference_to_road(centre, road, bmw_box(), fit, bad), ff::InvalidInput);
  EXPECT_THROW(ff::planner::fit_reference_to_road(centre, road, {.half_length = 0.0, .half_width = 1.0}, fit),
               ff::InvalidInput);
}

}  // namespace
