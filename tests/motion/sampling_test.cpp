#include "fastfrenet/motion/sampling.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/evaluate.hpp"
#include "fastfrenet/kernels/polynomial.hpp"
#include "fastfrenet/workload/reference_workload.hpp"

namespace ff = fastfrenet;
using ff::kernels::scalar::Coefficients;
using ff::kernels::scalar::evaluate_polynomial;

namespace {

TEST(Sampling, ReferenceGridCountsPerLevelAreThoseOfTheBenchmark) {
  const auto w = ff::planner::reference_workload();
  const std::size_t expected[] = {48, 180, 800, 3564, 12716, 87120};
  for (int level = 0; level <= 5; ++level) {
    const auto grid = ff::planner::reference_grid(level, w.state, w.sampling);
    EXPECT_EQ(grid.size(), expected[level]) << "level " << level;
    ff::soa::TrajectoryBatch b;
    ff::planner::fill_batch(grid, w.state, w.sampling, b);
    EXPECT_EQ(b.trajectory_count, expected[level]);
  }
}

TEST(Sampling, GridIsClippedToTheCurrentStateAndBounded) {
  const auto w = ff::planner::reference_workload();
  const auto g = ff::planner::reference_grid(2, w.state, w.sampling);
  EXPECT_NE(std::find(g.lon.begin(), g.lon.end(), w.state.s_dot), g.lon.end());
  EXPECT_NE(std::find(g.d1.begin(), g.d1.end(), w.state.d), g.d1.end());
  EXPECT_DOUBLE_EQ(g.lon.front(), 0.001);
  EXPECT_DOUBLE_EQ(g.lon.back(), 15.75);
  EXPECT_DOUBLE_EQ(g.d1.front(), -3.0);
  EXPECT_DOUBLE_EQ(g.d1.back(), 3.0);
  const std::vector<double> t2 = {1.1, 1.4, 1.7, 2.0, 2.3, 2.6, 2.9, 3.0};
  ASSERT_EQ(g.t1.size(), t2.size());
  for (std::size_t i = 0; i < t2.size(); ++i) EXPECT_NEAR(g.t1[i], t2[i], 1e-12);
}

/// Every trajectory of a filled batch meets its boundary conditions at 0 and t1.
void expect_boundary_conditions(const ff::soa::TrajectoryBatch& b, const ff::kernels::FrenetState& x0,
                                const ff::planner::SamplingGrid* grid) {
  for (std::size_t g = 0; g < b.group_size(); ++g) {
    Coefficients<double> lon;
    for (int k = 0; k < 6; ++k) lon[k] = b.group_lon[k][g];
    const double t1 = b.group_t1[g];
    const auto l0 = evaluate_polynomial(lon, 0.0), l1 = evaluate_polynomial(lon, t1);
    EXPECT_DOUBLE_EQ(l0.p, x0.s);
    EXPECT_DOUBLE_EQ(l0.dp, x0.s_dot);
    EXPECT_NEAR(l1.dp, b.group_v1[g], 1e-9);
    EXPECT_NEAR(l1.ddp, b.group_a1[g], 1e-9);
    EXPECT_NEAR(l1.p, b.group_s1[g], 1e-9);
    const bool arc = b.group_mode[g] == static_cast<std::uint8_t>(ff::soa::LateralMode::arc_length);
    for (std::uint32_t j = 0; j < b.group_count[g]; ++j) {
      const std::size_t s = b.group_slot_begin[g] + j;
      const Coefficients<double> lat = b.lateral_coefficients(s);
      const auto d0 = evaluate_polynomial(lat, 0.0), d1 = evaluate_polynomial(lat, b.group_u1[g]);
      EXPECT_DOUBLE_EQ(d0.p, x0.d);
      EXPECT_DOUBLE_EQ(d0.dp, arc ? x0.d_s : x0.d_dot);
      const auto end = b.lateral_end(s);
      EXPECT_NEAR(d1.p, end[0], 1e-9);
      EXPECT_NEAR(d1.dp, end[1], 1e-9);
      EXPECT_NEAR(d1.ddp, end[2], 1e-8);
      if (grid) {
        EXPECT_EQ(end[0], grid->d1[b.slot_lat_index[s]]);
      }
    }
  }
}

TEST(Sampling, FilledBatchMeetsBoundaryConditionsInBothModes) {
  auto w = ff::planner::reference_workload();
  w.state.d_dot = 0.3;
  w.state.d_ddot = -0.2;
  w.state.s_ddot = 0.5;
  for (double v0 : {10.0, 1.0}) {  // high-velocity (time) and low-velocity (arc-length) mode
    w.state.s_dot = v0;
    w.state.d_s = w.state.d_dot / v0;
    const auto grid = ff::planner::reference_grid(1, w.state, w.sampling);
    ff::soa::TrajectoryBatch b;
    ff::planner::fill_batch(grid, w.state, w.sampling, b);
    const auto mode = v0 < 2.0 ? ff::soa::LateralMode::arc_length : ff::soa::LateralMode::time;
    for (auto m : b.group_mode) EXPECT_EQ(m, static_cast<std::uint8_t>(mode));
    expect_boundary_conditions(b, w.state, &grid);
  }
}

TEST(Sampling, StoppingGroupsUseArcLengthAndSpanTheMinimumArc) {
  // From 10 m/s, groups that end below the low-velocity threshold are in arc length (low_velocity_end_in_arc_length),
  // the others in time; arc-length polynomials span at least low_velocity_min_arc_length and start from the arc
  // derivatives (lat_initial_arc), time ones from the time derivatives.
  auto w = ff::planner::reference_workload();
  w.state.s_dot = 10.0;
  w.state.d_dot = 0.3, w.state.d_s = 0.03;
  w.sampling.low_velocity_end_in_arc_length = true;
  w.sampling.low_velocity_min_arc_length = 10.0;
  const auto grid = ff::planner::reference_grid(2, w.state, w.sampling);
  ff::soa::TrajectoryBatch b;
  ff::planner::fill_batch(grid, w.state, w.sampling, b);
  std::size_t arc_groups = 0;
  for (std::size_t g = 0; g < b.group_size(); ++g) {
    const bool arc = b.group_mode[g] == static_cast<std::uint8_t>(ff::soa::LateralMode::arc_length);
    EXPECT_EQ(arc, b.group_v1[g] < w.sampling.low_velocity_threshold) << "group " << g;
    if (arc) {
      EXPECT_GE(b.group_u1[g], 10.0 - 1e-12);
    }
    arc_groups += arc;
  }
  EXPECT_EQ(arc_groups, 2 * grid.t1.size());  // two end speeds of the ten (0.001, 1.97 m/s) are below 2 m/s
  EXPECT_EQ(b.lat_initial_arc[1], w.state.d_s);
  EXPECT_EQ(b.lat_initial[1], w.state.d_dot);
  expect_boundary_conditions(b, w.state, &grid);
  // The peer's setting keeps one mode per batch.
  w.sampling.low_velocity_end_in_arc_length = false;
  ff::planner::fill_batch(grid, w.state, w.sampling, b);
  for (auto m : b.group_mode) EXPECT_EQ(m, static_cast<std::uint8_t>(ff::soa::LateralMode::time));
}

TEST(Sampling, AStopWithALateralMoveHasBoundedCurvatureOnlyInArcLength) {
  // From 15 m/s to a stop at t1 = 3 s while moving 0.5 m sideways. In time, d_ss = (d_tt - d_s s_ddot) / s_dot^2
  // grows without bound as s_dot -> 0: the path's curvature explodes at the stop and the curvature-rate check
  // fails. In arc length the same move is a smooth d(s).
  auto w = ff::planner::reference_workload();
  w.state.s_dot = 15.0, w.state.d = 0.5, w.state.d_dot = 0.0, w.state.d_s = 0.0, w.state.d_ddot = 0.0, w.state.d_ss = 0.0;
  const ff::planner::EndState stop{.t1 = 3.0, .v1 = 0.001, .d1 = 0.0};
  double peak[2] = {0.0, 0.0};
  bool feasible[2] = {};
  for (int arc = 0; arc < 2; ++arc) {
    w.sampling.low_velocity_end_in_arc_length = arc == 1;
    ff::soa::TrajectoryBatch b;
    ff::planner::fill_batch(std::span(&stop, 1), w.state, w.sampling, b);
    ASSERT_EQ(b.group_mode[0], static_cast<std::uint8_t>(arc ? ff::soa::LateralMode::arc_length : ff::soa::LateralMode::time));
    ff::kernels::evaluate(b, w.path.view(), w.evaluation, {ff::kernels::Precision::float64, ff::kernels::Isa::scalar});
    feasible[arc] = b.feasible[0] != 0;
    ff::soa::PointStates ps;
    const std::uint32_t slot = 0;
    ff::kernels::evaluate_states(b, std::span(&slot, 1), w.path.view(), w.evaluation,
                                 {ff::kernels::Precision::float64, ff::kernels::Isa::scalar}, ps);
    for (std::size_t i = 0; i + 1 < ps.points(); ++i)  // the reference's own curvature is at most 0.01 1/m
      peak[arc] = std::max(peak[arc], std::abs(ps.value(ff::soa::PointQuantity::curvature, 0, i)));
  }
  EXPECT_FALSE(feasible[0]);
  EXPECT_GT(peak[0], 0.1) << "time mode";  // measured 0.21 1/m a step before the stop
  EXPECT_GT(peak[0], 4.0 * peak[1]);
  EXPECT_TRUE(feasible[1]);
  EXPECT_LT(peak[1], 0.05) << "arc-length mode";
}

TEST(Sampling, PositionSamplingEndsAtTheSampledPosition) {
  const auto w = ff::planner::reference_workload();
  const auto grid = ff::planner::position_grid(1, w.state, w.sampling, 4.0);
  ff::soa::TrajectoryBatch b;
  ff::planner::fill_batch(grid, w.state, w.sampling, b);
  for (std::size_t g = 0; g < b.group_size(); ++g) {
    EXPECT_DOUBLE_EQ(b.group_s1[g], grid.lon[b.group_lon_index[g]]);
    EXPECT_DOUBLE_EQ(b.group_v1[g], 4.0);
  }
  expect_boundary_conditions(b, w.state, &grid);
}

TEST(Sampling, CallerEndStatesKeepTheirIndexAndGroupByLongitudinalMotion) {
  const auto w = ff::planner::reference_workload();
  std::vector<ff::planner::EndState> ends;
  for (int k = 0; k < 40; ++k) {
    ff::planner::EndState e;
    e.t1 = 1.0 + 0.5 * (k % 3);
    e.v1 = 8.0 + (k % 2);
    e.d1 = -2.0 + 0.1 * k;
    e.d1_dot = 0.05 * (k % 5);
    ends.push_back(e);
  }
  ff::soa::TrajectoryBatch b;
  ff::planner::fill_batch(ends, w.state, w.sampling, b);
  EXPECT_EQ(b.trajectory_count, ends.size());
  EXPECT_EQ(b.group_size(), 6u);
  std::vector<int> seen(ends.size(), 0);
  for (std::size_t s = 0; s < b.slot_size(); ++s) {
    if (b.is_padding(s)) continue;
    const auto& e = ends[b.slot_trajectory[s]];
    ++seen[b.slot_trajectory[s]];
    EXPECT_EQ(b.lateral_end(s)[0], e.d1);
    EXPECT_EQ(b.lateral_end(s)[1], e.d1_dot);
    EXPECT_EQ(b.group_t1[b.slot_group[s]], e.t1);
    EXPECT_EQ(b.group_v1[b.slot_group[s]], e.v1);
  }
  for (int c : seen) EXPECT_EQ(c, 1);
  expect_boundary_conditions(b, w.state, nullptr);
}

TEST(Sampling, ParsesThePeersThirteenColumnMatrix) {
  const std::string text =
      "# t0 t1 s0 ss0 sss0 ss1 sss1 d0 dd0 ddd0 d1 dd1 ddd1\n"
      "0, 2.0, 20.0, 10.0, 0.0, 12.0, 0.0, 0.2, 0.0, 0.0, 1.5, 0.0, 0.0\n"
      "\n"
      "0 3.0 20.0 10.0 0.0 8.0 0.0 0.2 0.0 0.0 -1.5 0.0 0.0   # comment\n";
  ff::kernels::FrenetState x0;
  const auto ends = ff::planner::parse_sampling_matrix(text, x0);
  ASSERT_EQ(ends.size(), 2u);
  EXPECT_EQ(x0.s, 20.0);
  EXPECT_EQ(x0.s_dot, 10.0);
  EXPECT_EQ(x0.d, 0.2);
  EXPECT_EQ(ends[1].t1, 3.0);
  EXPECT_EQ(ends[1].v1, 8.0);
  EXPECT_EQ(ends[1].d1, -1.5);
}

TEST(Sampling, BadInputGivesClearErrors) {
  const auto w = ff::planner::reference_workload();
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const ff::InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  ff::soa::TrajectoryBatch b;
  auto x0 = w.state;
  x0.d = std::nan("");
  EXPECT_NE(message([&] { ff::planner::reference_grid(2, x0, w.sampling); }).find("initial state d must be finite"),
            std::string::npos);
  x0 = w.state;
  x0.s_dot = std::numeric_limits<double>::infinity();
  EXPECT_NE(message([&] { ff::planner::fill_batch(ff::planner::SamplingGrid{}, x0, w.sampling, b); }).find("s_dot"),
            std::string::npos);
  EXPECT_NE(message([&] { ff::planner::fill_batch(ff::planner::SamplingGrid{}, w.state, w.sampling, b); }).find("empty"),
            std::string::npos);
  ff::planner::SamplingGrid g{{0.0}, {10.0}, {0.0}};
  EXPECT_NE(message([&] { ff::planner::fill_batch(g, w.state, w.sampling, b); }).find("t1 must be in (0, T"),
            std::string::npos);
  g.t1 = {3.5};
  EXPECT_NE(message([&] { ff::planner::fill_batch(g, w.state, w.sampling, b); }).find("t1 must be in (0, T"),
            std::string::npos);
  EXPECT_NE(message([&] { ff::planner::fill_batch(std::span<const ff::planner::EndState>{}, w.state, w.sampling, b); })
                .find("zero samples"),
            std::string::npos);
  EXPECT_NE(message([&] { ff::planner::reference_grid(-1, w.state, w.sampling); }).find("level"), std::string::npos);
  ff::kernels::FrenetState init;
  EXPECT_NE(message([&] { ff::planner::parse_sampling_matrix("0 1 2 3\n", init); }).find("expected 13 columns"),
            std::string::npos);
  EXPECT_NE(message([&] { ff::planner::parse_sampling_matrix("0 1 2 3 x 5 6 7 8 9 10 11 12\n", init); })
                .find("'x' is not a number"),
            std::string::npos);
  EXPECT_NE(message([&] {
              ff::planner::parse_sampling_matrix("0 1 20 10 0 9 0 0 0 0 1 0 0\n0 1 21 10 0 9 0 0 0 0 1 0 0\n", init);
            }).find("initial state differs"),
            std::string::npos);
}

}  // namespace
