// The kinematic single-track model against its closed-form solutions, and the closed loop with it and with a
// replanning interval.

#include <gtest/gtest.h>

#include <cmath>

#include <vector>

#include "fastfrenet/funnel/funnel.hpp"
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
  n = ff::planner::single_track_step(s, 0.0, 50.0, 0.1, v);      // above a_max (less 1e-9 of it: the friction circle)
  EXPECT_NEAR(n.velocity, 5.0 + v.a_max * 0.1, 1e-8);
  // Above v_switch the limit a_max v_switch / v holds at every instant (CommonRoad's acceleration constraint inside
  // the dynamics): v v' = a_max v_switch, so v(t)^2 = v0^2 + 2 a_max v_switch t.
  n = ff::planner::single_track_step({0, 0, 0, 30.0, 0}, 0.0, 50.0, 0.1, v);
  EXPECT_NEAR(n.velocity, std::sqrt(30.0 * 30.0 + 2.0 * v.a_max * v.v_switch * 0.1), 1e-9);
  // Braking from 0.5 m/s at 10 m/s^2 would stop within the step: the braking is eased to stop exactly at its end
  // (x = v0 dt / 2), never reversing (CommonRoad's model would reverse under constant braking).
  n = ff::planner::single_track_step({0, 0, 0, 0.5, 0}, 0.0, -10.0, 0.1, v);
  EXPECT_EQ(n.velocity, 0.0);
  EXPECT_NEAR(n.x, 0.5 * 0.1 / 2.0, 1e-12);
  n = ff::planner::single_track_step(n, 0.0, -10.0, 0.1, v);
  EXPECT_EQ(n.velocity, 0.0);
  EXPECT_THROW(ff::planner::single_track_step(s, NAN, 0.0, 0.1, v), ff::InvalidInput);
  EXPECT_THROW(ff::planner::single_track_step(s, 0.0, 0.0, 0.0, v), ff::InvalidInput);
}

TEST(SingleTrack, RearAxleAndCentreConvertAsCommonRoadDoes) {
  const ff::planner::VehicleParameters v;
  const SingleTrackState c{3.0, -2.0, 0.7, 9.0, 0.05};
  const SingleTrackState r = ff::planner::centre_to_rear_axle(c, v);
  // commonroad_dc KinematicSingleTrackDynamics: p_rear = p - b (cos, sin).
  EXPECT_DOUBLE_EQ(r.x, 3.0 - v.b * std::cos(0.7));
  EXPECT_DOUBLE_EQ(r.y, -2.0 - v.b * std::sin(0.7));
  const SingleTrackState back = ff::planner::rear_axle_to_centre(r, v);
  EXPECT_NEAR(back.x, c.x, 1e-12);
  EXPECT_NEAR(back.y, c.y, 1e-12);
}

TEST(SingleTrack, SteeringForACentreCurvatureDrivesTheCentreOnThatCircle) {
  const ff::planner::VehicleParameters v;
  for (double kappa : {0.01, -0.05, 0.12}) {
    const double delta = ff::planner::steering_for_centre_curvature(kappa, v);
    EXPECT_NEAR(ff::planner::centre_curvature(delta, v), kappa, 1e-12);
    // Constant steering: the rear axle drives the circle of radius L / tan(delta) about a fixed point; the centre,
    // b ahead of it, a circle about the same point, whose radius must be 1 / |kappa|.
    SingleTrackState r{0.0, 0.0, 0.0, 8.0, delta};
    const double R = v.wheelbase() / std::tan(delta);
    const double cx = 0.0, cy = R;  // the centre of the rear axle's circle (left of the heading for delta > 0)
    for (int k = 0; k < 20; ++k) {
      r = ff::planner::single_track_step(r, ff::planner::SingleTrackInputs{0.0, 0.0}, 0.1, v);
      const SingleTrackState c = ff::planner::rear_axle_to_centre(r, v);
      EXPECT_NEAR(std::hypot(c.x - cx, c.y - cy), 1.0 / std::abs(kappa), 1e-6) << kappa << " " << k;
      // The centre's course (its displacement over a short step) is the heading plus the sideslip.
      const SingleTrackState c2 =
          ff::planner::rear_axle_to_centre(ff::planner::single_track_step(r, ff::planner::SingleTrackInputs{}, 1e-4, v), v);
      EXPECT_NEAR(std::atan2(c2.y - c.y, c2.x - c.x), r.heading + ff::planner::centre_sideslip(delta, v), 1e-4);
    }
  }
}

TEST(SingleTrack, ConstraintsActInsideTheStepAsInCommonRoadsModel) {
  const ff::planner::VehicleParameters v;
  // At the steering limit a further rate is ignored (steering_constraints); a rate past the bound is clipped.
  auto n = ff::planner::single_track_step({0, 0, 0, 5.0, v.delta_max}, ff::planner::SingleTrackInputs{0.3, 0.0}, 0.1, v);
  EXPECT_DOUBLE_EQ(n.steering, v.delta_max);
  n = ff::planner::single_track_step({0, 0, 0, 5.0, 0.0}, ff::planner::SingleTrackInputs{2.0, 0.0}, 0.1, v);
  EXPECT_NEAR(n.steering, v.steering_rate_max * 0.1, 1e-12);
  // At v_max no further acceleration.
  n = ff::planner::single_track_step({0, 0, 0, v.v_max, 0.0}, ff::planner::SingleTrackInputs{0.0, 5.0}, 0.1, v);
  EXPECT_DOUBLE_EQ(n.velocity, v.v_max);
  EXPECT_THROW(ff::planner::single_track_step({0, 0, 0, 5.0, 0.0}, ff::planner::SingleTrackInputs{NAN, 0.0}, 0.1, v),
               ff::InvalidInput);
}

TEST(SingleTrack, TheBodyHeadingModelOfTheRoadCheckFollowsTheTrackedVehicle) {
  // The closed loop's tracker steers towards the angle whose circle has the plan's next curvature, and plans anew
  // from the state reached. Along curvatures falling from 0.16 to 0.10 1/m within 2 s, each step's plan (from the
  // vehicle's course and curvature now to the next curvature) places the next box with
  // single_track_body_headings (the funnel's) or with the pointwise sideslip course - asin(b kappa); the KS body
  // reached is the truth: it keeps the step's starting sideslip, off the pointwise one by the step's change of it.
  const ff::planner::VehicleParameters v;
  const double dt = 0.1;
  for (const double speed : {1.6, 3.0, 6.0}) {
    const int n = 21;
    const double delta0 = ff::planner::steering_for_centre_curvature(0.16, v);
    SingleTrackState rear{0.0, 0.0, 0.0, speed * std::cos(ff::planner::centre_sideslip(delta0, v)), delta0};
    double model_error = 0.0, pointwise_error = 0.0;
    for (int i = 1; i < n; ++i) {
      const double kappa_now = ff::planner::centre_curvature(rear.steering, v);
      const double course_now = rear.heading + ff::planner::centre_sideslip(rear.steering, v);
      const double kappa_next = 0.16 - 0.003 * i;
      const std::vector<double> kappa{kappa_now, kappa_next};
      const std::vector<double> course{course_now, course_now + speed * dt * 0.5 * (kappa_now + kappa_next)};
      std::vector<double> body(2);
      ff::planner::single_track_body_headings(course, kappa, v.b, body);
      EXPECT_NEAR(body[0], rear.heading, 1e-12);  // the current body: course less the current sideslip
      // As the closed loop: the rear-axle speed that gives the centre the plan's speed at the target steering.
      const double target = ff::planner::steering_for_centre_curvature(kappa_next, v);
      const double rear_speed = speed * std::cos(ff::planner::centre_sideslip(target, v));
      rear = ff::planner::single_track_step(rear, target, (rear_speed - rear.velocity) / dt, dt, v);
      model_error = std::max(model_error, std::abs(body[1] - rear.heading));
      pointwise_error = std::max(pointwise_error, std::abs(course[1] - std::asin(v.b * kappa_next) - rear.heading));
    }
    SCOPED_TRACE(speed);
    EXPECT_GT(pointwise_error, 2e-3);
    EXPECT_LT(model_error, 0.05 * pointwise_error) << model_error << " vs " << pointwise_error;
  }
  // A steady circle: the body is the course less asin(b kappa) everywhere.
  const std::vector<double> course{0.0, 0.1, 0.2}, kappa(3, 0.1);
  std::vector<double> body(3);
  ff::planner::single_track_body_headings(course, kappa, v.b, body);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(body[i], course[i] - std::asin(v.b * 0.1), 1e-12);
  std::vector<double> a(3), b(2);
  EXPECT_THROW(ff::planner::single_track_body_headings(a, b, 1.4, a), ff::InvalidInput);
}

TEST(ClosedLoopTracking, SingleTrackModelAndReplanningEveryThreeStepsReachTheGoal) {
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  auto cfg = ff::planner::PlannerConfig::defaults();
  cfg.tracking = ff::planner::PlannerConfig::Tracking::single_track;
  cfg.replan_interval = 3;
  const auto r = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  EXPECT_EQ(r.status, ff::planner::AgentStatus::goal_reached)
      << ff::planner::status_name(r.status) << ": " << r.message;
  // One planning cycle every third step.
  ASSERT_GE(r.cycles.size(), 2u);
  for (std::size_t i = 1; i < r.cycles.size(); ++i) EXPECT_EQ(r.cycles[i].step - r.cycles[i - 1].step, 3);
  EXPECT_NEAR(static_cast<double>(r.cycles.size()), std::ceil((r.ego.size() - 1) / 3.0), 1.0);
  // The steering angle the model reaches never changes faster than the rate limit: heading changes stay smooth.
  ASSERT_EQ(r.ego_steering.size(), r.ego.size());
  for (std::size_t i = 1; i < r.ego_steering.size(); ++i)
    EXPECT_LE(std::abs(r.ego_steering[i] - r.ego_steering[i - 1]), cfg.vehicle.steering_rate_max * s.dt + 1e-12)
        << "step " << i;
  cfg.replan_interval = 0;
  EXPECT_THROW(ff::planner::simulate(s, s.planning_problems.front(), cfg), ff::InvalidInput);
}

}  // namespace
