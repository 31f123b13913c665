// The YAML configuration: defaults, every section read, and errors that name the key.

#include "fastfrenet/simulation/config.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <map>
#include <set>
#include <string>
#include <vector>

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

/// The value planner_config_values gives for `key` ("" when there is none).
std::string value_of(const ff::planner::PlannerConfig& c, const std::string& key) {
  for (const auto& [k, v] : ff::planner::planner_config_values(c))
    if (k == key) return v;
  return "";
}

/// One document that sets keys of every section: each key set is read (asserted by name below), and the settings
/// derived from them follow (the evaluation grid, the ego box, the kinematic limits).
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
  const std::pair<const char*, const char*> read[] = {
      {"sampling.level", "3"}, {"sampling.dt", "0.05"}, {"sampling.horizon", "4"}, {"sampling.t_min", "1.5"},
      {"sampling.d_min", "-2.5"}, {"sampling.d_max", "2"}, {"sampling.low_velocity_threshold", "1"},
      {"weights.lateral_jerk", "0.4"}, {"weights.collision_probability", "2"}, {"weights.mahalanobis", "0.1"},
      {"vehicle.length", "5"}, {"vehicle.width", "2"}, {"vehicle.a_max", "8"}, {"behaviour.default_speed", "10"},
      {"behaviour.time_limit_factor", "2"}, {"behaviour.max_steps", "300"}, {"behaviour.replan_interval", "3"},
      {"behaviour.tracking", "single_track"}, {"behaviour.time_gap", "2"}, {"behaviour.overtake", "false"},
      {"behaviour.stop_at_route_end", "false"}, {"funnel.least_infeasible_fallback", "false"}, {"funnel.chunk", "8"},
      {"uncertainty.sigma0", "0.5"}, {"uncertainty.growth", "0.2"}, {"uncertainty.lateral_ratio", "0.3"},
      {"backend.precision", "double"}, {"backend.isa", "scalar"}};
  for (const auto& [key, value] : read) EXPECT_EQ(value_of(c, key), value) << key;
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
  // Found by scripts/fuzz (config target): a map or a list as a key threw yaml-cpp's own exception.
  EXPECT_NE(error_of("sampling:\n  ? {d_min: 1}\n  : 2\n").find("a key in 'sampling' is not a plain name (line 2)"),
            std::string::npos);
  EXPECT_NE(error_of("sampling:\n? d_min: -3.5\n  x: 1\n").find("a key in the document is not a plain name"),
            std::string::npos);  // the fuzzer's own input
  EXPECT_NE(error_of("? [sampling]\n: {level: 2}\n").find("a key in the document is not a plain name"), std::string::npos);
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

/// The documented configuration file (data/config/planner.yaml) lists every key, each with its default: the keys
/// of the file (read with yaml-cpp, not through the loader) are exactly the configuration's keys, and every value it
/// gives is the default's, key by key.
TEST(Config, TheShippedFileIsTheDefaults) {
  const std::string path = FASTFRENET_SOURCE_DIR "/data/config/planner.yaml";
  const auto defaults = ff::planner::planner_config_values(ff::planner::PlannerConfig::defaults());
  const auto shipped = ff::planner::planner_config_values(ff::planner::load_planner_config_file(path));
  ASSERT_EQ(shipped.size(), defaults.size());
  for (std::size_t i = 0; i < defaults.size(); ++i) {
    EXPECT_EQ(shipped[i].first, defaults[i].first);
    EXPECT_EQ(shipped[i].second, defaults[i].second) << "planner.yaml's " << shipped[i].first << " is not the default";
  }
  std::set<std::string> in_file;
  for (const auto& section : YAML::LoadFile(path))
    for (const auto& key : section.second) in_file.insert(section.first.as<std::string>() + "." + key.first.as<std::string>());
  std::set<std::string> known = {"adaptation.policy"};  // no default: the file names it in a comment only
  for (const auto& [key, value] : defaults) known.insert(key);
  for (const auto& key : known)
    if (key != "adaptation.policy") EXPECT_TRUE(in_file.count(key)) << "planner.yaml does not document " << key;
  for (const auto& key : in_file) EXPECT_TRUE(known.count(key)) << "planner.yaml has " << key << ", which no setting reads";
  EXPECT_GE(defaults.size(), 89u);  // the whole schema (89 keys now), not a section of it
}

/// Every key is read into its own setting: for each key a YAML document that sets it to another valid value changes
/// that key's value and no other one (a setter bound to the wrong field, or two keys to one field, fails here).
TEST(Config, EveryKeySetsItsOwnSettingAndNoOther) {
  const auto defaults = ff::planner::planner_config_values(ff::planner::PlannerConfig::defaults());
  const std::map<std::string, std::vector<std::string>> choices = {
      {"behaviour.tracking", {"perfect"}}, {"uncertainty.prediction", {"present"}},
      {"backend.precision", {"double"}},   {"backend.isa", {"scalar"}},
      {"funnel.max_risk", {"0.5"}}};
  for (std::size_t i = 0; i < defaults.size(); ++i) {
    const auto& [key, value] = defaults[i];
    std::vector<std::string> candidates;
    if (choices.count(key)) {
      candidates = choices.at(key);
    } else if (value == "true" || value == "false") {
      candidates = {value == "true" ? "false" : "true"};
    } else {
      const double v = std::stod(value);
      const bool whole = value.find_first_of(".e") == std::string::npos;
      for (const double c : whole ? std::vector<double>{v + 1, v - 1, v * 2}
                                  : std::vector<double>{v * 1.25 + 0.0625, v * 0.75, v + 0.5, v - 0.5, 0.5 * v})
        candidates.push_back(whole ? std::to_string(static_cast<long long>(c)) : std::to_string(c));
    }
    const auto dot = key.find('.');
    bool read = false;
    for (const auto& candidate : candidates) {
      ff::planner::PlannerConfig c;
      try {
        c = ff::planner::load_planner_config(key.substr(0, dot) + ": {" + key.substr(dot + 1) + ": " + candidate + "}");
      } catch (const ff::InvalidInput&) {
        continue;  // out of this key's range or inconsistent with the other defaults: try the next value
      }
      const auto changed = ff::planner::planner_config_values(c);
      ASSERT_EQ(changed.size(), defaults.size());
      for (std::size_t j = 0; j < defaults.size(); ++j) {
        if (j == i) {
          EXPECT_NE(changed[j].second, defaults[j].second) << key << ": " << candidate << " did not change it";
        } else {
          EXPECT_EQ(changed[j].second, defaults[j].second) << key << ": " << candidate << " changed " << defaults[j].first;
        }
      }
      read = true;
      break;
    }
    EXPECT_TRUE(read) << key << ": no other valid value found among the candidates";
  }
}

/// planner_config_to_yaml writes a document that reads back to the same values, for a configuration far from the
/// defaults (the EveryKey test's changes, all at once).
TEST(Config, TheWrittenDocumentReadsBack) {
  const auto c = ff::planner::load_planner_config(R"(
sampling: {level: 4, dt: 0.05, horizon: 4.0, t_min: 1.5, d_min: -2.5, d_max: 2.0, fallback_level: -1}
weights: {lateral_jerk: 0.4, collision_probability: 2.0, mahalanobis: 0.1, acceleration: 0.123456789012345}
behaviour: {tracking: perfect, overtake: false, max_steps: 300, time_gap: 1.7}
funnel: {max_risk: 0.7, chunk: 8}
uncertainty: {prediction: present}
backend: {precision: double, isa: scalar}
)");
  const std::string yaml = ff::planner::planner_config_to_yaml(c);
  EXPECT_EQ(ff::planner::planner_config_values(ff::planner::load_planner_config(yaml)),
            ff::planner::planner_config_values(c))
      << yaml;
  EXPECT_NE(yaml.find("  acceleration: 0.123456789012345\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("  max_risk: 0.7\n"), std::string::npos) << yaml;
  EXPECT_NE(ff::planner::planner_config_to_yaml(ff::planner::PlannerConfig::defaults()).find("  max_risk: inf\n"),
            std::string::npos);
}

}  // namespace
