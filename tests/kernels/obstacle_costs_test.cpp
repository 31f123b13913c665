// The obstacle cost terms against independent truth: the collision probability against a brute-force 2-D
// integration of the Gaussian density over the ego rectangle, and the whole obstacle stage (every backend) against
// terms summed directly from the per-point states of the trajectory kernel.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/obstacle_terms.hpp"
#include "fastfrenet/kernels/obstacles.hpp"
#include "fastfrenet/workload/reference_workload.hpp"
#include "test_support.hpp"

namespace ff = fastfrenet;
using ff::kernels::scalar::ObstaclePoint;

namespace {

ObstaclePoint<double> obstacle_point(double x, double y, double cxx, double cxy, double cyy) {
  ff::kernels::ObstacleSteps o;
  o.resize(1, 1);
  o.set(0, 0, x, y, cxx, cxy, cyy);
  o.prepare();
  return {x, y, cxx, cxy, cyy, o.inv_xx[0], o.inv_xy[0], o.inv_yy[0], o.reach[0]};
}

/// Mass of N(mean, cov) over the rectangle centred at (x, y) with heading theta: composite 4-point Gauss-Legendre
/// over the rectangle in its own frame (pu x pv panels), the density evaluated in world coordinates.
double brute_force_probability(double x, double y, double theta, double hl, double hw, double mx, double my,
                               double cxx, double cxy, double cyy, int pu = 80, int pv = 40) {
  const double det = cxx * cyy - cxy * cxy;
  const double ixx = cyy / det, ixy = -cxy / det, iyy = cxx / det;
  const double norm = 1.0 / (2.0 * std::numbers::pi * std::sqrt(det));
  const double node[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
  const double weight[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
  const double c = std::cos(theta), s = std::sin(theta);
  double sum = 0.0;
  for (int a = 0; a < pu; ++a)
    for (int b = 0; b < pv; ++b)
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
          const double u = -hl + (a + 0.5 * (node[i] + 1.0)) * (2 * hl / pu);
          const double v = -hw + (b + 0.5 * (node[j] + 1.0)) * (2 * hw / pv);
          const double dx = x + c * u - s * v - mx, dy = y + s * u + c * v - my;
          const double q = ixx * dx * dx + 2 * ixy * dx * dy + iyy * dy * dy;
          sum += weight[i] * weight[j] * norm * std::exp(-0.5 * q);
        }
  return sum * (hl / pu) * (hw / pv);
}

TEST(CollisionProbability, MatchesBruteForceIntegrationTo1e4) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-4.0, 4.0), angle(-3.1, 3.1), sigma(0.1, 2.0), ratio(0.1, 1.0);
  double worst = 0.0, worst_f = 0.0;
  int inside = 0;
  for (int k = 0; k < 300; ++k) {
    const double sg = sigma(rng), r = ratio(rng), phi = angle(rng);
    const double l1 = sg * sg, l2 = r * sg * sg, cp = std::cos(phi), sp = std::sin(phi);
    const double cxx = l1 * cp * cp + l2 * sp * sp, cyy = l1 * sp * sp + l2 * cp * cp, cxy = (l1 - l2) * cp * sp;
    const double x = pos(rng), y = pos(rng), theta = angle(rng);
    const double mx = 0.5 * pos(rng), my = 0.5 * pos(rng);
    const double truth = brute_force_probability(x, y, theta, 2.25, 0.9, mx, my, cxx, cxy, cyy);
    inside += truth > 0.05;
    const auto o = obstacle_point(mx, my, cxx, cxy, cyy);
    const double p = ff::kernels::scalar::collision_probability<double>(x, y, std::cos(theta), std::sin(theta),
                                                                         2.25, 0.9, o);
    const ObstaclePoint<float> of{float(mx), float(my), float(cxx), float(cxy), float(cyy), float(o.inv_xx),
                                  float(o.inv_xy), float(o.inv_yy), float(o.reach)};
    const float pf = ff::kernels::scalar::collision_probability<float>(
        float(x), float(y), float(std::cos(theta)), float(std::sin(theta)), 2.25f, 0.9f, of);
    worst = std::max(worst, std::abs(p - truth));
    worst_f = std::max(worst_f, std::abs(double(pf) - truth));
  }
  EXPECT_GT(inside, 50) << "the cases should overlap the rectangle often";
  EXPECT_LT(worst, 1e-4);
  EXPECT_LT(worst_f, 1e-4);
  std::printf("collision probability vs brute force: worst %.2e (double), %.2e (float)\n", worst, worst_f);
}

TEST(CollisionProbability, LimitsAndCull) {
  // A tight Gaussian at the centre: all its mass is inside; far away: none.
  const auto centre = obstacle_point(0.0, 0.0, 0.01, 0.0, 0.01);
  EXPECT_NEAR(ff::kernels::scalar::collision_probability<double>(0.0, 0.0, 1.0, 0.0, 2.25, 0.9, centre), 1.0, 3e-5);
  EXPECT_EQ(ff::kernels::scalar::collision_probability<double>(10.0, 0.0, 1.0, 0.0, 2.25, 0.9, centre), 0.0);
  // A wide isotropic Gaussian centred on the rectangle: the product of two 1-D masses.
  const double sg = 1.5;
  const auto wide = obstacle_point(0.0, 0.0, sg * sg, 0.0, sg * sg);
  const double expect = std::erf(2.25 / (sg * std::sqrt(2.0))) * std::erf(0.9 / (sg * std::sqrt(2.0)));
  for (double th : {0.0, 0.7, 2.0})
    EXPECT_NEAR(ff::kernels::scalar::collision_probability<double>(0.0, 0.0, std::cos(th), std::sin(th), 2.25, 0.9,
                                                                   wide),
                expect, 1e-6);
}

TEST(ObstacleSteps, RejectsBadPredictions) {
  ff::kernels::ObstacleSteps o;
  o.resize(2, 3);
  o.set(0, 0, 1.0, 2.0, 1.0, 0.0, 1.0);
  o.set(1, 2, std::nan(""), 0.0, 1.0, 0.0, 1.0);
  try {
    o.prepare();
    FAIL() << "NaN accepted";
  } catch (const ff::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("obstacle 1 at step 2"), std::string::npos) << e.what();
  }
  o.set(1, 2, 0.0, 0.0, 1.0, 2.0, 1.0);  // eigenvalues -1, 3
  EXPECT_THROW(o.prepare(), ff::InvalidInput);
  o.set(1, 2, 0.0, 0.0, 1.0, 0.0, 0.0);  // singular
  EXPECT_THROW(o.prepare(), ff::InvalidInput);
  o.set(1, 2, 0.0, 0.0, 1.0, 0.5, 1.0);
  EXPECT_NO_THROW(o.prepare());
  EXPECT_THROW(o.set(2, 0, 0, 0, 1, 0, 1), ff::InvalidInput);
}

/// The whole stage on the level-2 workload with the 3-obstacle variant: per trajectory, the three terms summed
/// directly (trapezoid rule over the kernel's own per-point states, brute-force probability) for a sample of
/// feasible slots, and every backend against the scalar double stage.
TEST(ObstacleStage, EqualsDirectSumsOverThePointStatesOnEveryBackend) {
  auto w = ff::planner::reference_workload();
  w.evaluation.weights[ff::soa::CostTerm::distance_to_obstacles] = 0.3;
  w.evaluation.weights[ff::soa::CostTerm::mahalanobis] = 0.1;
  const auto obstacles = ff::planner::reference_obstacles(w, 3);
  const ff::kernels::ObstacleCostSettings cs;  // every weight is > 0 here, so every term is integrated
  const auto grid = ff::planner::reference_grid(2, w.state, w.sampling);
  ff::soa::TrajectoryBatch ref;
  ff::planner::fill_batch(grid, w.state, w.sampling, ref);
  ff::kernels::evaluate(ref, w.path.view(), w.evaluation, ff::test::kReference);
  const std::vector<double> kernel_total(ref.total_cost.begin(), ref.total_cost.end());
  ff::kernels::evaluate_obstacle_costs(ref, w.path.view(), w.evaluation, obstacles, cs, ff::test::kReference);

  // Direct sums for every 11th feasible slot (the Gaussians here have sigma >= 0.3 m: 30 x 12 panels suffice).
  std::vector<std::uint32_t> slots;
  for (std::uint32_t s = 0; s < ref.slot_size(); s += 11)
    if (!ref.is_padding(s) && ref.feasible[s]) slots.push_back(s);
  ASSERT_GT(slots.size(), 15u);
  ff::soa::PointStates ps;
  ff::kernels::evaluate_states(ref, slots, w.path.view(), w.evaluation, ff::test::kReference, ps);
  const auto& g = w.evaluation.grid;
  using Q = ff::soa::PointQuantity;
  double largest_probability = 0.0, worst_excess = 0.0;
  for (std::size_t r = 0; r < slots.size(); ++r) {
    double prob = 0.0, dist = 0.0, maha = 0.0;
    for (std::size_t i = 0; i < g.points; ++i) {
      const double wt = (i == 0 || i + 1 == g.points) ? 0.5 * g.dt : g.dt;
      const double x = ps.value(Q::x, r, i), y = ps.value(Q::y, r, i), th = ps.value(Q::heading, r, i);
      for (std::size_t o = 0; o < obstacles.obstacles; ++o) {
        const std::size_t k = obstacles.index(o, i);
        const double dx = obstacles.x[k] - x, dy = obstacles.y[k] - y;
        prob += wt * brute_force_probability(x, y, th, cs.ego_half_length, cs.ego_half_width, obstacles.x[k],
                                             obstacles.y[k], obstacles.cov_xx[k], obstacles.cov_xy[k],
                                             obstacles.cov_yy[k], 30, 12);
        dist += wt / std::max(dx * dx + dy * dy, cs.min_distance * cs.min_distance);
        const double q = obstacles.inv_xx[k] * dx * dx + 2 * obstacles.inv_xy[k] * dx * dy + obstacles.inv_yy[k] * dy * dy;
        maha += wt * (1.0 - static_cast<double>(i) * g.dt / g.horizon()) / std::max(std::sqrt(q), cs.min_mahalanobis);
      }
    }
    const std::uint32_t s = slots[r];
    largest_probability = std::max(largest_probability, prob);
    // Relative, since many values are below 1e-3; plus what the stage leaves out on purpose: points whose
    // probability bound is below its 3e-7 culling tolerance (31 points x 0.1 s x 3 obstacles: < 3e-6).
    EXPECT_NEAR(ref.cost[6][s], prob, 1e-3 * prob + 3e-6) << "slot " << s;
    worst_excess = std::max(worst_excess, std::abs(ref.cost[6][s] - prob) - 1e-3 * prob);
    EXPECT_NEAR(ref.cost[7][s], dist, 1e-5 * dist) << "slot " << s;
    EXPECT_NEAR(ref.cost[8][s], maha, 1e-5 * maha) << "slot " << s;
    const auto& wt = w.evaluation.weights.weight;
    EXPECT_NEAR(ref.total_cost[s], kernel_total[s] + wt[6] * ref.cost[6][s] + wt[7] * ref.cost[7][s] + wt[8] * ref.cost[8][s],
                1e-5 * std::abs(ref.total_cost[s]));
  }
  EXPECT_GT(largest_probability, 0.01) << "some sampled trajectories should come close to an obstacle";
  std::printf("collision probability stage vs brute force: at most %.2e beyond 0.1 %% relative\n", worst_excess);

  const ff::kernels::Executor two(2);
  for (const auto& backend : ff::test::supported_backends()) {
    const bool f32 = backend.precision == ff::kernels::Precision::float32;
    SCOPED_TRACE(std::string(ff::kernels::isa_name(backend.isa)) + " " +
                 std::string(ff::kernels::precision_name(backend.precision)));
    ff::soa::TrajectoryBatch b;
    ff::planner::fill_batch(grid, w.state, w.sampling, b);
    ff::kernels::evaluate(b, w.path.view(), w.evaluation, backend, &two);
    ff::kernels::evaluate_obstacle_costs(b, w.path.view(), w.evaluation, obstacles, cs, backend, &two);
    // The probability may take the closed form in one backend and the quadrature in another where a lane sits on
    // the switch (rounding): they differ by the quadrature's error, < 1e-5 per point and obstacle. The other terms
    // are smooth: relative agreement.
    const double switch_tolerance = 1e-5 * g.horizon() * static_cast<double>(obstacles.obstacles);
    double worst_probability = 0.0, worst[2] = {0, 0};
    for (std::size_t s = 0; s < b.slot_size(); ++s) {
      if (b.is_padding(s) || !ref.feasible[s]) continue;
      worst_probability = std::max(worst_probability, std::abs(double(b.cost[6][s]) - ref.cost[6][s]));
      for (int t = 0; t < 2; ++t) {
        const double a = b.cost[7 + t][s], e = ref.cost[7 + t][s];
        worst[t] = std::max(worst[t], std::abs(a - e) / std::abs(e));
      }
    }
    EXPECT_LT(worst_probability, switch_tolerance + (f32 ? 1e-4 : 0.0));
    for (int t = 0; t < 2; ++t) EXPECT_LT(worst[t], f32 ? 1e-5 : 1e-9) << "term " << 7 + t;
  }
}

/// The stage tests an obstacle only at the points where some lane of the group can be within its reach (GroupNear):
/// with many obstacles scattered on and beside the road (most far from most trajectories), the collision term of
/// the scalar reference must equal the direct sum of the same collision_probability over the kernel's own poses
/// and every obstacle, to rounding; and every backend must agree with the reference as in the test above.
TEST(ObstacleStage, TestsOnlyNearObstaclesAndLosesNothing) {
  auto w = ff::planner::reference_workload();  // probability weight only: the stage may skip far obstacles
  const std::size_t n = w.evaluation.grid.points, count = 40;
  ff::kernels::ObstacleSteps obstacles;
  obstacles.resize(count, n);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> along(-20.0, 120.0), across(-9.0, 9.0), speed(0.0, 14.0), spread(0.1, 1.0);
  const ff::kernels::ReferencePathView path = w.path.view();
  for (std::size_t o = 0; o < count; ++o) {
    const double s0 = along(rng), d = across(rng), v = speed(rng), sigma = spread(rng);
    for (std::size_t i = 0; i < n; ++i) {
      if (o % 5 == 0 && i < 4) continue;  // some appear late
      const double s = std::clamp(s0 + v * static_cast<double>(i) * w.evaluation.grid.dt, 0.0, w.path.length());
      const auto knot = static_cast<std::size_t>(s / w.path.spacing());  // a knot of the path, offset sideways
      const double th = w.path.theta()[knot];
      const ff::planner::Point2 p{w.path.x()[knot] - d * std::sin(th), w.path.y()[knot] + d * std::cos(th)};
      const double sg = sigma * (1.0 + 0.05 * static_cast<double>(i));
      obstacles.set(o, i, p.x, p.y, sg * sg, 0.3 * sg * sg * (o % 3 == 0 ? 1.0 : -0.5), 0.6 * sg * sg);
    }
  }
  obstacles.prepare();
  const ff::kernels::ObstacleCostSettings cs;
  const auto grid = ff::planner::reference_grid(2, w.state, w.sampling);
  ff::soa::TrajectoryBatch ref;
  ff::planner::fill_batch(grid, w.state, w.sampling, ref);
  ff::kernels::evaluate(ref, path, w.evaluation, ff::test::kReference);
  ff::kernels::evaluate_obstacle_costs(ref, path, w.evaluation, obstacles, cs, ff::test::kReference);
  const auto profile = ff::kernels::profile_obstacle_stage(ref, path, w.evaluation, obstacles, cs, ff::test::kReference);
  std::uint64_t calls = 0;
  for (const auto& c : profile.obstacle) calls += c.calls;
  // The lists leave most (point, obstacle) pairs out: far fewer calls than vectors x points x obstacles.
  EXPECT_LT(calls, profile.stage.vector_points * count / 3);
  EXPECT_GT(calls, 0u);

  std::vector<std::uint32_t> slots;
  for (std::uint32_t s = 0; s < ref.slot_size(); ++s)
    if (!ref.is_padding(s) && ref.feasible[s]) slots.push_back(s);
  ff::soa::PointStates ps;
  ff::kernels::evaluate_states(ref, slots, path, w.evaluation, ff::test::kReference, ps);
  using Q = ff::soa::PointQuantity;
  std::vector<ObstaclePoint<double>> points(obstacles.obstacles * n);
  for (std::size_t k = 0; k < points.size(); ++k)
    points[k] = {obstacles.x[k],      obstacles.y[k],      obstacles.cov_xx[k], obstacles.cov_xy[k], obstacles.cov_yy[k],
                 obstacles.inv_xx[k], obstacles.inv_xy[k], obstacles.inv_yy[k], obstacles.reach[k]};
  double largest = 0.0;
  std::size_t touching = 0;
  for (std::size_t r = 0; r < slots.size(); ++r) {
    double prob = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double wt = (i == 0 || i + 1 == n) ? 0.5 * w.evaluation.grid.dt : w.evaluation.grid.dt;
      const double x = ps.value(Q::x, r, i), y = ps.value(Q::y, r, i), th = ps.value(Q::heading, r, i);
      for (std::size_t o = 0; o < count; ++o) {
        const std::size_t k = obstacles.index(o, i);
        if (!obstacles.present[k]) continue;
        prob += wt * ff::kernels::scalar::collision_probability<double>(x, y, std::cos(th), std::sin(th),
                                                                        cs.ego_half_length, cs.ego_half_width, points[k]);
      }
    }
    largest = std::max(largest, prob);
    touching += prob > 0.0 ? 1 : 0;
    // evaluate_states' heading comes from its own formula: agreement to ~1e-8 relative, not bit for bit.
    EXPECT_NEAR(ref.cost[6][slots[r]], prob, 1e-7 * prob + 1e-12) << "slot " << slots[r];
  }
  EXPECT_GT(largest, 0.01);
  EXPECT_GT(touching, slots.size() / 4) << "most trajectories should pass near some obstacle";

  for (const auto& backend : ff::test::supported_backends()) {
    SCOPED_TRACE(std::string(ff::kernels::isa_name(backend.isa)) + " " +
                 std::string(ff::kernels::precision_name(backend.precision)));
    ff::soa::TrajectoryBatch b;
    ff::planner::fill_batch(grid, w.state, w.sampling, b);
    ff::kernels::evaluate(b, path, w.evaluation, backend);
    ff::kernels::evaluate_obstacle_costs(b, path, w.evaluation, obstacles, cs, backend);
    const bool f32 = backend.precision == ff::kernels::Precision::float32;
    double worst = 0.0;
    for (std::uint32_t s : slots) worst = std::max(worst, std::abs(double(b.cost[6][s]) - ref.cost[6][s]));
    EXPECT_LT(worst, 1e-5 * w.evaluation.grid.horizon() * 4.0 + (f32 ? 1e-4 : 0.0));
    // Bit for bit the same as testing every obstacle at every point (all_terms integrates the distance terms too,
    // which need every pose: then no list is used), with and without the screen in the same pass.
    ff::soa::TrajectoryBatch every;
    ff::planner::fill_batch(grid, w.state, w.sampling, every);
    ff::kernels::evaluate(every, path, w.evaluation, backend);
    ff::kernels::ObstacleCostSettings all = cs;
    all.all_terms = true;
    ff::kernels::evaluate_obstacle_costs(every, path, w.evaluation, obstacles, all, backend);
    std::size_t differing = 0;
    for (std::size_t s = 0; s < b.slot_size(); ++s) differing += b.cost[6][s] != every.cost[6][s] ? 1 : 0;
    EXPECT_EQ(differing, 0u);
  }
}

TEST(ObstacleStage, RejectsMismatchedInput) {
  auto w = ff::planner::reference_workload();
  const auto grid = ff::planner::reference_grid(0, w.state, w.sampling);
  ff::soa::TrajectoryBatch b;
  ff::planner::fill_batch(grid, w.state, w.sampling, b);
  ff::kernels::evaluate(b, w.path.view(), w.evaluation, ff::test::kReference);
  ff::kernels::ObstacleSteps o;
  o.resize(1, 10);  // the grid has 31 points
  o.set(0, 0, 0, 0, 1, 0, 1);
  o.prepare();
  EXPECT_THROW(ff::kernels::evaluate_obstacle_costs(b, w.path.view(), w.evaluation, o, {}, ff::test::kReference),
               ff::InvalidInput);
  ff::kernels::ObstacleSteps unprepared;
  unprepared.resize(1, 31);
  EXPECT_THROW(ff::kernels::evaluate_obstacle_costs(b, w.path.view(), w.evaluation, unprepared, {}, ff::test::kReference),
               ff::InvalidInput);
}

}  // namespace
