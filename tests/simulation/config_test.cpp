// The YAML configuration: defaults, every section read, and errors that name the key.

#include "fastfrenet/simulation/config.hpp"

#include <gtest/gtest.h>

#include <string>

#include "fastfrenet/kernels/errors.hpp"

namespace ff = fastfrenet;

namespace {

std::string error_of(const std::string& yaml) {
  try {
    ff::planner::load_planner_config(yaml);
  } catch (const ff::InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(Config, EmptyDocumentGivesTheDefaults) {
  const auto d = ff::planner::PlannerConfig::defaults();
  const auto c = ff::planner::load_planner_config("");
  EXPECT_EQ(c.level, d.level);
  EXPECT_EQ(c.evaluation.grid.points, 31u);
  EXPECT_EQ(c.evaluation.weights.weight, d.evaluation.weights.weight);
  EXPECT_TRUE(c.funnel.least_infeasible_fallback);
}

TEST(Config, ReadsEverySection) {
  const auto c = ff::planner::load_planner_config(R"(
sampling: {level: 3, dt: 0.05, horizon: 4.0, t_min: 1.5, d_min: -2.5, d_max: 2.0, low_velocity_threshold: 1.0}
weights: {lateral_jerk: 0.4, collision_probability: 2.0, mahalanobis: 0.1}
vehicle: {length: 5.0, width: 2.0, a_max: 8.0}
behaviour: {default_speed: 10.0, time_limit_factor: 2.0, max_steps: 300, replan_interval: 3, tracking: single_track,
            time_gap: 2.0, overtake: false, stop_at_route_end: false}
funnel: {least_infeasible_fallback: false, chunk: 8}
uncertainty: {sigma0: 0.5, growth: 0.2, lateral_ratio: 0.3}
backend: {precision: double, isa: scalar}
)");
  EXPECT_EQ(c.level, 3);
  EXPECT_DOUBLE_EQ(c.sampling.dt, 0.05);
  EXPECT_EQ(c.evaluation.grid.points, 81u);  // 4 s at 0.05 s
  EXPECT_DOUBLE_EQ(c.evaluation.grid.dt, 0.05);
  EXPECT_DOUBLE_EQ(c.sampling.d_min, -2.5);
  EXPECT_DOUBLE_EQ(c.evaluation.weights[ff::soa::CostTerm::lateral_jerk], 0.4);
  EXPECT_DOUBLE_EQ(c.evaluation.weights[ff::soa::CostTerm::collision_probability], 2.0);
  EXPECT_DOUBLE_EQ(c.evaluation.weights[ff::soa::CostTerm::velocity_offset], 1.0);  // default kept
  EXPECT_DOUBLE_EQ(c.vehicle.length, 5.0);
  EXPECT_DOUBLE_EQ(c.funnel.ego_half_length, 2.5);
  EXPECT_DOUBLE_EQ(c.sampling.a_max, 8.0);
  EXPECT_DOUBLE_EQ(c.evaluation.limits.a_max, 8.0);
  EXPECT_EQ(c.max_steps, 300);
  EXPECT_EQ(c.replan_interval, 3);
  EXPECT_EQ(c.tracking, ff::planner::PlannerConfig::Tracking::single_track);
  EXPECT_DOUBLE_EQ(c.behavior.time_gap, 2.0);
  EXPECT_FALSE(c.behavior.overtake);
  EXPECT_FALSE(c.behavior.stop_at_route_end);
  EXPECT_DOUBLE_EQ(c.behavior.standstill_gap, 3.0);  // default kept
  EXPECT_FALSE(c.funnel.least_infeasible_fallback);
  EXPECT_EQ(c.funnel.chunk, 8u);
  EXPECT_DOUBLE_EQ(c.uncertainty.sigma0, 0.5);
  EXPECT_EQ(c.backend.precision, ff::kernels::Precision::float64);
  EXPECT_EQ(c.backend.isa, ff::kernels::Isa::scalar);
}

TEST(Config, ErrorsNameTheKey) {
  EXPECT_NE(error_of("sampling: {levle: 2}").find("unknown key 'sampling.levle' (known: "), std::string::npos);
  EXPECT_NE(error_of("samplng: {level: 2}").find("unknown section 'samplng'"), std::string::npos);
  EXPECT_NE(error_of("weights: {jerkk: 1}").find("'weights.jerkk'"), std::string::npos);
  EXPECT_NE(error_of("sampling: {level: 9}").find("'sampling.level' must be an integer in [0, 7]"), std::string::npos);
  EXPECT_NE(error_of("sampling: {dt: -0.1}").find("'sampling.dt' = -0.1 is out of range"), std::string::npos);
  EXPECT_NE(error_of("weights: {jerk: fast}").find("'weights.jerk' must be a number, got 'fast'"), std::string::npos);
  EXPECT_NE(error_of("weights: {jerk: .nan}").find("'weights.jerk' must be finite"), std::string::npos);
  EXPECT_NE(error_of("sampling: {d_min: 2, d_max: 1}").find("d_min must not exceed"), std::string::npos);
  EXPECT_NE(error_of("backend: {precision: half}").find("'backend.precision' must be float or double"), std::string::npos);
  EXPECT_NE(error_of("funnel: {least_infeasible_fallback: maybe}").find("true or false"), std::string::npos);
  EXPECT_NE(error_of("sampling: [1, 2]").find("'sampling' must be a map"), std::string::npos);
  EXPECT_NE(error_of("sampling: {level: 2").find("not valid YAML"), std::string::npos);
  EXPECT_NE(error_of("- a\n- b").find("must be a map of sections"), std::string::npos);
  EXPECT_THROW(ff::planner::load_planner_config_file("/nonexistent/planner.yaml"), ff::InvalidInput);
  EXPECT_NE(error_of("uncertainty: {prediction: future}").find("'uncertainty.prediction' must be recorded or present"),
            std::string::npos);
  EXPECT_NE(error_of("behaviour: {tracking: ideal}").find("must be perfect or single_track"), std::string::npos);
  // A folder is no configuration (it would open as an empty stream and read as the defaults).
  try {
    ff::planner::load_planner_config_file(FASTFRENET_SOURCE_DIR "/data/config");
    ADD_FAILURE() << "a directory must be an error";
  } catch (const ff::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
}

TEST(Config, ReadsThePredictionSourceAndTracking) {
  const auto c = ff::planner::load_planner_config("uncertainty: {prediction: present}\nbehaviour: {tracking: perfect}");
  EXPECT_EQ(c.prediction, ff::planner::PredictionSource::present);
  EXPECT_EQ(c.tracking, ff::planner::PlannerConfig::Tracking::perfect);
  const auto d = ff::planner::PlannerConfig::defaults();
  EXPECT_EQ(d.prediction, ff::planner::PredictionSource::recorded);
  EXPECT_EQ(d.tracking, ff::planner::PlannerConfig::Tracking::single_track);
}

}  // namespace

namespace {

/// The documented configuration file (data/config/planner.yaml) lists every key with its default.
TEST(Config, TheShippedFileIsTheDefaults) {
  const auto c = ff::planner::load_planner_config_file(FASTFRENET_SOURCE_DIR "/data/config/planner.yaml");
  const auto d = ff::planner::PlannerConfig::defaults();
  EXPECT_EQ(c.level, d.level);
  EXPECT_EQ(c.evaluation.weights.weight, d.evaluation.weights.weight);
  EXPECT_DOUBLE_EQ(c.vehicle.length, d.vehicle.length);
  EXPECT_DOUBLE_EQ(c.uncertainty.growth, d.uncertainty.growth);
  EXPECT_EQ(c.max_steps, d.max_steps);
  EXPECT_EQ(c.funnel.max_risk, d.funnel.max_risk);
  EXPECT_EQ(c.occlusion.enabled, d.occlusion.enabled);
  EXPECT_EQ(c.occlusion.rays, d.occlusion.rays);
  EXPECT_DOUBLE_EQ(c.occlusion.sensor_range, d.occlusion.sensor_range);
  EXPECT_DOUBLE_EQ(c.occlusion.vehicle_speed, d.occlusion.vehicle_speed);
  EXPECT_DOUBLE_EQ(c.occlusion.margin, d.occlusion.margin);
  EXPECT_EQ(c.backend.isa, d.backend.isa);
  EXPECT_EQ(c.backend.precision, d.backend.precision);
}

}  // namespace
