// Weight adaptation: the policy's arithmetic against the closed form, the policy file's checks, the example file,
// and the closed loop using the adapted weights in every cycle.

#include "fastfrenet/behavior/weight_adaptation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/simulation/closed_loop.hpp"
#include "fastfrenet/simulation/config.hpp"
#include "fixtures/scenario.hpp"

namespace ff = fastfrenet;
using ff::planner::SituationFeatures;
using ff::soa::CostTerm;

namespace {

SituationFeatures features(double base) {
  SituationFeatures f;
  for (std::size_t i = 0; i < SituationFeatures::count; ++i) f.values[i] = base + 0.05 * static_cast<double>(i);
  return f;
}

/// Two tanh units over the features, then two linear outputs.
ff::planner::WeightPolicy two_layer(double max_factor) {
  ff::planner::WeightPolicy::Layer hidden{SituationFeatures::count, 2, {}, {0.1, -0.2}, true};
  for (std::size_t r = 0; r < 2; ++r)
    for (std::size_t c = 0; c < SituationFeatures::count; ++c) hidden.weights.push_back(r == 0 ? 0.3 : -0.1 * static_cast<double>(c));
  ff::planner::WeightPolicy::Layer out{2, 2, {1.5, 0.5, -2.0, 1.0}, {0.0, 0.3}, false};
  return ff::planner::WeightPolicy({hidden, out}, {CostTerm::collision_probability, CostTerm::velocity_offset}, max_factor);
}

TEST(WeightAdaptation, ThePolicyComputesTheLayersAndScalesTheWeights) {
  const auto f = features(0.2);
  // By hand: h0 = tanh(0.1 + 0.3 sum x), h1 = tanh(-0.2 - 0.1 sum c x_c); y0 = 1.5 h0 + 0.5 h1, y1 = -2 h0 + h1 + 0.3.
  double sum = 0.0, weighted = 0.0;
  for (std::size_t c = 0; c < SituationFeatures::count; ++c) sum += f.values[c], weighted += static_cast<double>(c) * f.values[c];
  const double h0 = std::tanh(0.1 + 0.3 * sum), h1 = std::tanh(-0.2 - 0.1 * weighted);
  const double y0 = 1.5 * h0 + 0.5 * h1, y1 = -2.0 * h0 + h1 + 0.3;
  const auto policy = two_layer(100.0);
  const auto y = policy.outputs(f);
  ASSERT_EQ(y.size(), 2u);
  EXPECT_NEAR(y[0], y0, 1e-12);
  EXPECT_NEAR(y[1], y1, 1e-12);
  ff::kernels::CostWeights w;
  w[CostTerm::collision_probability] = 0.2, w[CostTerm::velocity_offset] = 1.0, w[CostTerm::lateral_jerk] = 0.7;
  policy.adapt(f, w);
  EXPECT_NEAR(w[CostTerm::collision_probability], 0.2 * std::exp(y0), 1e-12);
  EXPECT_NEAR(w[CostTerm::velocity_offset], std::exp(y1), 1e-12);
  EXPECT_DOUBLE_EQ(w[CostTerm::lateral_jerk], 0.7);  // not an output: unchanged
  // max_factor bounds the change both ways.
  ff::kernels::CostWeights c;
  c[CostTerm::collision_probability] = 1.0, c[CostTerm::velocity_offset] = 1.0;
  two_layer(1.1).adapt(f, c);
  EXPECT_NEAR(c[CostTerm::collision_probability], y0 > 0 ? 1.1 : 1.0 / 1.1, 1e-12);
  EXPECT_NEAR(c[CostTerm::velocity_offset], y1 > 0 ? 1.1 : 1.0 / 1.1, 1e-12);
}

TEST(WeightAdaptation, ThePolicyFileIsCheckedAndNamesWhatIsWrong) {
  const auto example = ff::planner::WeightPolicy::from_file(FASTFRENET_SOURCE_DIR "/data/config/weight-policy-example.yaml");
  ASSERT_EQ(example.terms().size(), 2u);
  EXPECT_EQ(example.terms()[0], CostTerm::collision_probability);
  // The example by hand: near traffic (nearest 0.1, 5 near) raises collision_probability.
  SituationFeatures f;
  f.values[SituationFeatures::nearest_obstacle] = 0.1, f.values[SituationFeatures::obstacles_near] = 0.5;
  f.values[SituationFeatures::leader_gap] = 1.0;
  const double h0 = std::tanh(1.0 - 2.0 * 0.1 + 1.5 * 0.5), h1 = std::tanh(1.0 - 1.5);
  EXPECT_NEAR(example.outputs(f)[0], h0 + 0.5 * h1, 1e-12);
  EXPECT_NEAR(example.outputs(f)[1], -0.7 * h1, 1e-12);

  const std::string inputs =
      "inputs: [ego_speed, target_speed, ego_acceleration, lateral_offset, leader_gap, closing_speed, "
      "nearest_obstacle, obstacles_near, phantoms, last_optimal]\n";
  const std::string layer = "layers:\n  - {weights: [[0, 0, 0, 0, 0, 0, 0, 0, 0, 1]], bias: [0], activation: linear}\n";
  EXPECT_NO_THROW(ff::planner::WeightPolicy::from_yaml(inputs + "outputs: [jerk]\n" + layer));
  auto message = [](const std::string& doc) {
    try {
      (void)ff::planner::WeightPolicy::from_yaml(doc);
    } catch (const ff::InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message(inputs + "outputs: [jerkk]\n" + layer).find("unknown cost term 'jerkk'"), std::string::npos);
  EXPECT_NE(message("inputs: [ego_speed]\noutputs: [jerk]\n" + layer).find("'inputs' must list"), std::string::npos);
  EXPECT_NE(message(inputs + "outputs: [jerk, jerk]\n" + layer).find("1 outputs for 2 terms"), std::string::npos);
  EXPECT_NE(message(inputs + "outputs: [jerk]\nlayers:\n  - {weights: [[0, 0, 0]], bias: [0]}\n").find("takes 3 inputs"),
            std::string::npos);
  EXPECT_NE(message(inputs + "outputs: [jerk]\nlayers:\n  - {weights: [[0, 0, 0, 0, 0, 0, 0, 0, 0, 1], [0]], bias: [0, 0]}\n")
                .find("rows of different lengths"), std::string::npos);
  EXPECT_NE(message(inputs + "outputs: [jerk]\nlayers:\n  - {weights: [[0, 0, 0, 0, 0, 0, 0, 0, 0, .nan]], bias: [0]}\n")
                .find("finite"), std::string::npos);
  EXPECT_NE(message(inputs + "outputs: [jerk]\nlayers:\n  - {weights: [[0, 0, 0, 0, 0, 0, 0, 0, 0, 1]], bias: [0], activation: relu}\n")
                .find("activation must be tanh or linear"), std::string::npos);
  EXPECT_NE(message(inputs + "outputs: [jerk]\nmax_factor: 0.5\n" + layer).find("max_factor"), std::string::npos);
  EXPECT_NE(message(inputs + "outputs: [jerk]\nlayer: []\n").find("unknown key 'layer'"), std::string::npos);
  EXPECT_THROW(ff::planner::WeightPolicy::from_file("/nonexistent/policy.yaml"), ff::InvalidInput);
  // YAML that is valid but not names where names belong (found by the config fuzzer for the configuration: a map
  // as a key threw yaml-cpp's own exception): errors that name it, not yaml-cpp's exceptions.
  EXPECT_NE(message("? [inputs]\n: 1\n").find("not a plain name"), std::string::npos);
  EXPECT_NE(message("inputs: [[ego_speed]]\n").find("'inputs' must be a list of names"), std::string::npos);
  EXPECT_NE(message(inputs + "outputs: [jerk]\nlayers:\n  - {weights: [[0, 0, 0, 0, 0, 0, 0, 0, 0, 1]], bias: [0], "
                             "activation: {a: 1}}\n").find("activation must be tanh or linear"), std::string::npos);
}

TEST(WeightAdaptation, TheClosedLoopPlansEveryCycleWithTheAdaptedWeights) {
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  auto cfg = ff::planner::PlannerConfig::defaults();
  std::vector<SituationFeatures> seen;
  cfg.weight_adapter = [&](const SituationFeatures& f, ff::kernels::CostWeights& w) {
    seen.push_back(f);
    w[CostTerm::distance_to_reference] *= 0.5;
  };
  const auto r = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  EXPECT_EQ(r.status, ff::planner::AgentStatus::goal_reached)
      << r.message;
  ASSERT_EQ(seen.size(), r.cycles.size());
  for (const auto& c : r.cycles) {
    EXPECT_DOUBLE_EQ(c.weights[static_cast<std::size_t>(CostTerm::distance_to_reference)], 2.5) << "step " << c.step;
    EXPECT_DOUBLE_EQ(c.weights[static_cast<std::size_t>(CostTerm::velocity_offset)], 1.0);
  }
  for (const auto& f : seen)
    for (double v : f.values) EXPECT_TRUE(v >= -1.0 && v <= 1.0);
  EXPECT_NEAR(seen[0][SituationFeatures::ego_speed], 8.0 / cfg.vehicle.v_max, 1e-9);  // the initial 8 m/s
  EXPECT_DOUBLE_EQ(seen[0][SituationFeatures::last_optimal], 1.0);
  // The test scenario's car 21 starts 8 m ahead of the ego in its lane: near, and the nearest road user.
  EXPECT_NEAR(seen[0][SituationFeatures::nearest_obstacle], 8.0 / 50.0, 1e-9);
  EXPECT_GE(seen[0][SituationFeatures::obstacles_near], 0.1);
  // Without adaptation the weights are the configured ones.
  const auto plain = ff::planner::simulate(s, s.planning_problems.front(), ff::planner::PlannerConfig::defaults());
  EXPECT_DOUBLE_EQ(plain.cycles[0].weights[static_cast<std::size_t>(CostTerm::distance_to_reference)], 5.0);
}

TEST(WeightAdaptation, AnAdapterThatBreaksTheWeightsEndsTheRunWithAReason) {
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  auto cfg = ff::planner::PlannerConfig::defaults();
  cfg.weight_adapter = [](const SituationFeatures&, ff::kernels::CostWeights& w) { w[CostTerm::jerk] = std::nan(""); };
  const auto r = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  EXPECT_EQ(r.status, ff::planner::AgentStatus::error);
  EXPECT_NE(r.message.find("weight adapter set jerk"), std::string::npos) << r.message;
}

TEST(WeightAdaptation, TheConfigurationReadsAPolicyBesideIt) {
  const auto dir = std::filesystem::temp_directory_path() / "fastfrenet-weight-policy-test";
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(FASTFRENET_SOURCE_DIR "/data/config/weight-policy-example.yaml", dir / "policy.yaml",
                             std::filesystem::copy_options::overwrite_existing);
  std::ofstream(dir / "planner.yaml") << "adaptation:\n  policy: policy.yaml\n";
  const auto cfg = ff::planner::load_planner_config_file((dir / "planner.yaml").string());
  EXPECT_TRUE(static_cast<bool>(cfg.weight_adapter));
  std::ofstream(dir / "broken.yaml") << "adaptation:\n  policy: missing.yaml\n";
  try {
    (void)ff::planner::load_planner_config_file((dir / "broken.yaml").string());
    ADD_FAILURE() << "a missing policy file was accepted";
  } catch (const ff::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("missing.yaml"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(static_cast<bool>(ff::planner::PlannerConfig::defaults().weight_adapter));
  std::filesystem::remove_all(dir);
}

}  // namespace
