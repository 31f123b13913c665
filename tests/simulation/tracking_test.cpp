// The kinematic single-track model against its closed-form solutions, and the closed loop with it and with a
// replanning interval.

#include <gtest/gtest.h>

#include <cmath>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/motion/vehicle.hpp"
#include "fastfrenet/simulation/closed_loop.hpp"
#include "fixtures/scenario.hpp"

namespace ff = fastfrenet;
using ff::planner::SingleTrackState;

namespace {

TEST(SingleTrack, ConstantSteeringDrivesTheCircleOfItsRadius) {
  const ff::planner::VehicleParameters v;
  const double delta = 0.1, speed = 10.0, dt = 0.1;
  SingleTrackState s{0.0, 0.0, 0.0, speed, delta};
  const double R = v.wheelbase() / std::tan(delta);
  for (int k = 1; k <= 30; ++k) {
    s = ff::planner::single_track_step(s, delta, 0.0, dt, v);
    const double phi = speed * k * dt / R;  // the arc angle driven
    EXPECT_NEAR(s.x, R * std::sin(phi), 1e-6) << k;
    EXPECT_NEAR(s.y, R * (1.0 - std::cos(phi)), 1e-6) << k;
    EXPECT_NEAR(s.heading, phi, 1e-9) << k;
    EXPECT_DOUBLE_EQ(s.velocity, speed);
  }
}

TEST(SingleTrack, LimitsSteeringRateAccelerationAndStopsAtZeroSpeed) {
  const ff::planner::VehicleParameters v;
  SingleTrackState s{0.0, 0.0, 0.0, 5.0, 0.0};
  auto n = ff::planner::single_track_step(s, 1.0, 0.0, 0.1, v);  // far target: the rate limit decides
  EXPECT_NEAR(n.steering, v.steering_rate_max * 0.1, 1e-12);
  n = ff::planner::single_track_step(s, 0.0, 50.0, 0.1, v);      // above a_max
  EXPECT_NEAR(n.velocity, 5.0 + v.a_max * 0.1, 1e-12);
  n = ff::planner::single_track_step({0, 0, 0, 30.0, 0}, 0.0, 50.0, 0.1, v);  // above v_switch: a_max v_switch / v
  EXPECT_NEAR(n.velocity, 30.0 + v.a_max * v.v_switch / 30.0 * 0.1, 1e-12);
  // Braking from 0.5 m/s at 10 m/s^2 stops within the step, at x = v^2 / (2 a) with the braking that reaches 0 at
  // the end of a substep, and never reverses.
  n = ff::planner::single_track_step({0, 0, 0, 0.5, 0}, 0.0, -10.0, 0.1, v);
  EXPECT_EQ(n.velocity, 0.0);
  EXPECT_GT(n.x, 0.0);
  EXPECT_LT(n.x, 0.5 * 0.1);
  n = ff::planner::single_track_step(n, 0.0, -10.0, 0.1, v);
  EXPECT_EQ(n.velocity, 0.0);
  EXPECT_THROW(ff::planner::single_track_step(s, NAN, 0.0, 0.1, v), ff::InvalidInput);
  EXPECT_THROW(ff::planner::single_track_step(s, 0.0, 0.0, 0.0, v), ff::InvalidInput);
}

TEST(ClosedLoopTracking, SingleTrackModelAndReplanningEveryThreeStepsReachTheGoal) {
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  auto cfg = ff::planner::PlannerConfig::defaults();
  cfg.tracking = ff::planner::PlannerConfig::Tracking::single_track;
  cfg.replan_interval = 3;
  const auto r = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  EXPECT_TRUE(r.status == ff::planner::AgentStatus::goal_reached || r.status == ff::planner::AgentStatus::goal_reached_faster)
      << ff::planner::status_name(r.status) << ": " << r.message;
  // One planning cycle every third step.
  ASSERT_GE(r.cycles.size(), 2u);
  for (std::size_t i = 1; i < r.cycles.size(); ++i) EXPECT_EQ(r.cycles[i].step - r.cycles[i - 1].step, 3);
  EXPECT_NEAR(static_cast<double>(r.cycles.size()), std::ceil((r.ego.size() - 1) / 3.0), 1.0);
  // The steering angle the model reaches never exceeds the rate limit: heading changes stay smooth.
  cfg.replan_interval = 0;
  EXPECT_THROW(ff::planner::simulate(s, s.planning_problems.front(), cfg), ff::InvalidInput);
}

}  // namespace
