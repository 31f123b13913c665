// Predictions from the scenario: the recorded future (CommonRoad's convention) and the causal mode that sees only
// the present, against the recorded motion itself.

#include "fastfrenet/funnel/prediction.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fixtures/scenario.hpp"

namespace ff = fastfrenet;
using ff::planner::PredictionSource;

namespace {

/// The test scenario whose car 21 drives straight along y = 1.75 at 10 m/s until step 10, then on a circle of
/// radius 20 m to the left (yaw rate 0.5 rad/s), recorded to step 40.
ff::planner::Scenario turning_car() {
  auto s = ff::planner::read_commonroad(ff::test::kScenario);
  auto& car = *std::find_if(s.obstacles.begin(), s.obstacles.end(), [](const auto& o) { return o.id == 21; });
  car.trajectory.clear();
  const double v = 10.0, R = 20.0, dt = s.dt;
  for (int k = 1; k <= 40; ++k) {
    ff::planner::State st;
    st.time_step = k, st.velocity = v;
    if (k <= 10) {
      st.position = {10.0 + v * dt * k, 1.75};
    } else {
      const double phi = v * dt * (k - 10) / R;
      st.position = {20.0 + R * std::sin(phi), 1.75 + R * (1.0 - std::cos(phi))};
      st.orientation = phi;
    }
    car.trajectory.push_back(st);
  }
  return s;
}

const ff::planner::PredictedObstacle& car(const std::vector<ff::planner::PredictedObstacle>& p) {
  return *std::find_if(p.begin(), p.end(), [](const auto& o) { return o.id == 21; });
}

TEST(Prediction, RecordedFollowsTheFileAndPresentSeesOnlyTheCurrentMotion) {
  const auto s = turning_car();
  const std::size_t steps = 31;
  // At step 5 the car still drives straight: the recorded prediction already turns after step 10, the causal one
  // goes straight on at 10 m/s.
  const auto recorded = predict_from_scenario(s, 5, steps, {}, PredictionSource::recorded);
  const auto present = predict_from_scenario(s, 5, steps, {}, PredictionSource::present);
  const auto& r = car(recorded);
  const auto& p = car(present);
  const auto& rec = *std::find_if(s.obstacles.begin(), s.obstacles.end(), [](const auto& o) { return o.id == 21; });
  for (std::size_t i = 0; i < steps; ++i) {
    ASSERT_TRUE(p.states[i].has_value()) << i;
    EXPECT_NEAR(p.states[i]->position.x, 15.0 + 1.0 * static_cast<double>(i), 1e-9) << i;
    EXPECT_NEAR(p.states[i]->position.y, 1.75, 1e-9) << i;
    ASSERT_TRUE(r.states[i].has_value()) << i;
    EXPECT_NEAR(r.states[i]->position.x, rec.state_at(5 + static_cast<int>(i))->position.x, 1e-12) << i;
    EXPECT_NEAR(r.states[i]->position.y, rec.state_at(5 + static_cast<int>(i))->position.y, 1e-12) << i;
  }
  EXPECT_GT(r.states[30]->position.y - p.states[30]->position.y, 5.0) << "the recorded future turns, the present does not know";
}

TEST(Prediction, PresentOnACircleContinuesTheCircle) {
  // At step 20 the car turns at 0.5 rad/s: constant velocity and the last step's turn rate reproduce the recorded
  // circle (the recording is exactly that motion) until the recording ends at step 40; after it the causal
  // prediction goes on, the recorded one has the car gone.
  const auto s = turning_car();
  const auto& rec = *std::find_if(s.obstacles.begin(), s.obstacles.end(), [](const auto& o) { return o.id == 21; });
  const auto p = car(predict_from_scenario(s, 20, 31, {}, PredictionSource::present));
  const auto r = car(predict_from_scenario(s, 20, 31, {}, PredictionSource::recorded));
  for (int i = 0; i <= 20; ++i) {
    const auto truth = rec.state_at(20 + i);
    ASSERT_TRUE(truth && p.states[i]) << i;
    EXPECT_NEAR(p.states[i]->position.x, truth->position.x, 1e-9) << i;
    EXPECT_NEAR(p.states[i]->position.y, truth->position.y, 1e-9) << i;
    EXPECT_NEAR(p.states[i]->orientation, truth->orientation, 1e-9) << i;
  }
  EXPECT_TRUE(p.states[25].has_value());
  EXPECT_FALSE(r.states[25].has_value());
  // Its covariance grows as the model says, from the present.
  EXPECT_NEAR(std::sqrt(p.states[10]->cov_xx + p.states[10]->cov_yy),
              std::hypot(0.3 + 0.5 * 1.0, 0.5 * (0.3 + 0.5 * 1.0)), 1e-9);
}

TEST(Prediction, PresentLeavesOutWhatIsNotThereYet) {
  auto s = turning_car();
  auto& c = *std::find_if(s.obstacles.begin(), s.obstacles.end(), [](const auto& o) { return o.id == 21; });
  for (auto& st : c.trajectory) st.time_step += 10;  // appears at step 10 (its initial state moved too)
  c.initial->time_step = 10;
  const auto present = predict_from_scenario(s, 5, 31, {}, PredictionSource::present);
  EXPECT_TRUE(std::none_of(present.begin(), present.end(), [](const auto& o) { return o.id == 21; }));
  const auto recorded = predict_from_scenario(s, 5, 31, {}, PredictionSource::recorded);
  EXPECT_TRUE(std::any_of(recorded.begin(), recorded.end(), [](const auto& o) { return o.id == 21; }));
}

}  // namespace
