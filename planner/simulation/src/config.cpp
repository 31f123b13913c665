#include "fastfrenet/simulation/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include "fastfrenet/behavior/weight_adaptation.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/evaluate.hpp"

namespace fastfrenet::planner {
namespace {

[[noreturn]] void fail(const std::string& message) { throw InvalidInput("config: " + message); }

double number(const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) fail("'" + key + "' must be a number");
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) fail("'" + key + "' must be finite, got " + n.Scalar());
    return v;
  } catch (const YAML::Exception&) {
    fail("'" + key + "' must be a number, got '" + n.Scalar() + "'");
  }
}

/// A section: a map of known keys to setters; anything else is an error listing what is allowed.
using Setter = std::function<void(const YAML::Node&, const std::string& key)>;
void section(const YAML::Node& root, const std::string& name, const std::map<std::string, Setter>& keys) {
  const YAML::Node s = root[name];
  if (!s) return;
  if (!s.IsMap()) fail("'" + name + "' must be a map of keys");
  for (const auto& kv : s) {
    const std::string key = kv.first.as<std::string>();
    const auto it = keys.find(key);
    if (it == keys.end()) {
      std::string known;
      for (const auto& [k, _] : keys) known += (known.empty() ? "" : ", ") + k;
      fail("unknown key '" + name + "." + key + "' (known: " + known + ")");
    }
    it->second(kv.second, name + "." + key);
  }
}

Setter real(double& target, double lo, double hi, bool lo_open = false) {
  return [&target, lo, hi, lo_open](const YAML::Node& n, const std::string& key) {
    const double v = number(n, key);
    if ((lo_open ? v <= lo : v < lo) || v > hi) {
      std::ostringstream o;
      o << "'" << key << "' = " << v << " is out of range " << (lo_open ? "(" : "[") << lo << ", " << hi << "]";
      fail(o.str());
    }
    target = v;
  };
}

Setter boolean(bool& target) {
  return [&target](const YAML::Node& n, const std::string& key) {
    try {
      target = n.as<bool>();
    } catch (const YAML::Exception&) {
      fail("'" + key + "' must be true or false");
    }
  };
}

Setter integer(int& target, int lo, int hi) {
  return [&target, lo, hi](const YAML::Node& n, const std::string& key) {
    const double v = number(n, key);
    if (v != std::floor(v) || v < lo || v > hi)
      fail("'" + key + "' must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + n.Scalar());
    target = static_cast<int>(v);
  };
}

}  // namespace

PlannerConfig load_planner_config(std::string_view text, const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    fail(std::string("not valid YAML: ") + e.what());
  }
  PlannerConfig c = PlannerConfig::defaults();
  if (root.IsNull()) return c;
  if (!root.IsMap()) fail("the document must be a map of sections");
  static const char* kSections[] = {"sampling", "weights", "vehicle", "behaviour", "reference", "funnel",
                                    "uncertainty", "occlusion", "adaptation", "backend"};
  for (const auto& kv : root) {
    const std::string name = kv.first.as<std::string>();
    bool known = false;
    for (const char* s : kSections) known = known || name == s;
    if (!known)
      fail("unknown section '" + name +
           "' (known: sampling, weights, vehicle, behaviour, reference, funnel, uncertainty, occlusion, adaptation, "
           "backend)");
  }
  section(root, "sampling", {{"level", integer(c.level, 0, 7)},
                             {"fallback_level", integer(c.fallback_level, -1, 7)},
                             {"dt", real(c.sampling.dt, 0.0, 1.0, true)},
                             {"horizon", real(c.sampling.horizon, 0.0, 25.0, true)},
                             {"t_min", real(c.sampling.t_min, 0.0, 25.0, true)},
                             {"d_min", real(c.sampling.d_min, -20.0, 20.0)},
                             {"d_max", real(c.sampling.d_max, -20.0, 20.0)},
                             {"low_velocity_threshold", real(c.sampling.low_velocity_threshold, 0.0, 20.0)},
                             {"low_velocity_min_arc_length", real(c.sampling.low_velocity_min_arc_length, 0.0, 100.0)},
                             {"low_velocity_end_in_arc_length", boolean(c.sampling.low_velocity_end_in_arc_length)}});
  std::map<std::string, Setter> weights;
  for (std::size_t k = 0; k < soa::kNumCostTerms; ++k)
    weights[std::string(soa::cost_term_name(static_cast<soa::CostTerm>(k)))] = real(c.evaluation.weights.weight[k], 0.0, 1e6);
  section(root, "weights", weights);
  section(root, "vehicle", {{"length", real(c.vehicle.length, 0.0, 30.0, true)},
                            {"width", real(c.vehicle.width, 0.0, 5.0, true)},
                            {"a", real(c.vehicle.a, 0.0, 10.0, true)},
                            {"b", real(c.vehicle.b, 0.0, 10.0, true)},
                            {"a_max", real(c.vehicle.a_max, 0.0, 30.0, true)},
                            {"v_switch", real(c.vehicle.v_switch, 0.0, 100.0, true)},
                            {"v_max", real(c.vehicle.v_max, 0.0, 100.0, true)},
                            {"delta_max", real(c.vehicle.delta_max, 0.0, 1.5, true)},
                            {"steering_rate_max", real(c.vehicle.steering_rate_max, 0.0, 10.0, true)}});
  BehaviorSettings& b = c.behavior;
  section(root, "behaviour", {{"default_speed", real(c.default_speed, 0.0, 100.0)},
                              {"time_limit_factor", real(c.time_limit_factor, 1.0, 100.0)},
                              {"max_steps", integer(c.max_steps, 1, 1000000)},
                              {"replan_interval", integer(c.replan_interval, 1, 100)},
                              {"tracking",
                               [&](const YAML::Node& n, const std::string& key) {
                                 const std::string v = n.IsScalar() ? n.Scalar() : "";
                                 if (v == "perfect") c.tracking = PlannerConfig::Tracking::perfect;
                                 else if (v == "single_track") c.tracking = PlannerConfig::Tracking::single_track;
                                 else fail("'" + key + "' must be perfect or single_track, got '" + v + "'");
                               }},
                              {"time_gap", real(b.time_gap, 0.0, 10.0)},
                              {"standstill_gap", real(b.standstill_gap, 0.0, 50.0)},
                              {"gap_gain", real(b.gap_gain, 0.0, 10.0, true)},
                              {"lookahead", real(b.lookahead, 0.0, 1000.0)},
                              {"corridor_margin", real(b.corridor_margin, 0.0, 10.0)},
                              {"overtake", boolean(b.overtake)},
                              {"overtake_min_speed_gain", real(b.overtake_min_speed_gain, 0.0, 50.0)},
                              {"overtake_max_time", real(b.overtake_max_time, 0.0, 120.0)},
                              {"overtake_safety_time", real(b.overtake_safety_time, 0.0, 30.0)},
                              {"overtake_acceleration", real(b.overtake_acceleration, 0.0, 20.0)},
                              {"comfortable_deceleration", real(b.comfortable_deceleration, 0.0, 20.0, true)},
                              {"red_light_max_deceleration", real(b.red_light_max_deceleration, 0.0, 20.0, true)},
                              {"stop_margin", real(b.stop_margin, 0.0, 50.0)},
                              {"stop_at_route_end", boolean(b.stop_at_route_end)},
                              {"goal_arrival_margin", real(b.goal_arrival_margin, 0.0, 600.0)},
                              {"goal_hold_margin", real(b.goal_hold_margin, 0.0, 100.0)},
                              {"goal_early_lead", real(b.goal_early_lead, 0.0, 60.0)},
                              {"curve_offset", boolean(b.curve_offset)},
                              {"curve_offset_max", real(b.curve_offset_max, 0.0, 5.0)},
                              {"lateral_acceleration_max", real(b.lateral_acceleration_max, 0.0, 20.0)},
                              {"curve_rate_share", real(b.curve_rate_share, 0.0, 10.0, true)},
                              {"goal_approach_time", real(b.goal_approach_time, 0.0, 60.0)},
                              {"goal_approach_min_distance", real(b.goal_approach_min_distance, 0.0, 1000.0)},
                              {"goal_velocity_preview", real(b.goal_velocity_preview, 0.0, 30.0)},
                              {"route_replan_offset", real(c.route_replan_offset, 0.0, 100.0, true)},
                              {"route_candidates", integer(c.route_candidates, 1, 10)},
                              {"route_choice_hold", real(c.route_choice_hold, 0.0, 600.0)}});
  section(root, "reference", {{"fit_tolerance", real(c.fit.tolerance, 0.0, 10.0, true)},
                              {"knot_spacing", real(c.fit.knot_spacing, 0.0, 100.0, true)},
                              {"spacing", real(c.fit.spacing, 0.0, 10.0, true)}});
  int chunk = static_cast<int>(c.funnel.chunk);
  section(root, "funnel", {{"least_infeasible_fallback", boolean(c.funnel.least_infeasible_fallback)},
                           {"chunk", integer(chunk, 1, 4096)},
                           {"collision_margin", real(c.funnel.collision_margin, 0.0, 10.0)},
                           {"max_risk", [&](const YAML::Node& n, const std::string& key) {
                              if (n.IsScalar() && (n.Scalar() == "inf" || n.Scalar() == ".inf"))
                                c.funnel.max_risk = std::numeric_limits<double>::infinity();
                              else
                                real(c.funnel.max_risk, 0.0, 2.0)(n, key);  // harm is at most 2
                            }}});
  c.funnel.chunk = static_cast<std::size_t>(chunk);
  section(root, "uncertainty", {{"sigma0", real(c.uncertainty.sigma0, 0.0, 100.0, true)},
                                {"growth", real(c.uncertainty.growth, 0.0, 100.0)},
                                {"lateral_ratio", real(c.uncertainty.lateral_ratio, 0.0, 100.0, true)},
                                {"prediction", [&](const YAML::Node& n, const std::string& key) {
                                   const std::string v = n.IsScalar() ? n.Scalar() : "";
                                   if (v == "recorded") c.prediction = PredictionSource::recorded;
                                   else if (v == "present") c.prediction = PredictionSource::present;
                                   else fail("'" + key + "' must be recorded or present, got '" + v + "'");
                                 }}});
  OcclusionSettings& o = c.occlusion;
  section(root, "occlusion", {{"enabled", boolean(o.enabled)},
                              {"sensor_range", real(o.sensor_range, 0.0, 500.0, true)},
                              {"rays", integer(o.rays, 8, 100000)},
                              {"lookahead", real(o.lookahead, 0.0, 500.0, true)},
                              {"spacing", real(o.spacing, 0.05, 10.0, true)},
                              {"pedestrians", boolean(o.pedestrians)},
                              {"pedestrian_min_offset", real(o.pedestrian_min_offset, 0.0, 50.0)},
                              {"pedestrian_max_offset", real(o.pedestrian_max_offset, 0.0, 50.0)},
                              {"pedestrian_speed", real(o.pedestrian_speed, 0.0, 20.0, true)},
                              {"vehicles", boolean(o.vehicles)},
                              {"vehicle_lookback", real(o.vehicle_lookback, 0.0, 500.0, true)},
                              {"vehicle_speed", real(o.vehicle_speed, 0.0, 100.0, true)},
                              {"speed_cap", boolean(o.speed_cap)},
                              {"deceleration", real(o.deceleration, 0.0, 20.0, true)},
                              {"margin", real(o.margin, 0.0, 20.0)}});
  section(root, "adaptation", {{"policy", [&](const YAML::Node& n, const std::string& key) {
                                 if (!n.IsScalar() || n.Scalar().empty()) fail("'" + key + "' must be a file name");
                                 std::filesystem::path file(n.Scalar());
                                 if (file.is_relative() && !base_dir.empty()) file = std::filesystem::path(base_dir) / file;
                                 c.weight_adapter =
                                     policy_adapter(std::make_shared<const WeightPolicy>(WeightPolicy::from_file(file.string())));
                               }}});
  section(root, "backend",
          {{"precision",
            [&](const YAML::Node& n, const std::string& key) {
              const std::string v = n.IsScalar() ? n.Scalar() : "";
              if (v == "float") c.backend.precision = kernels::Precision::float32;
              else if (v == "double") c.backend.precision = kernels::Precision::float64;
              else fail("'" + key + "' must be float or double, got '" + v + "'");
            }},
           {"isa", [&](const YAML::Node& n, const std::string& key) {
              const std::string v = n.IsScalar() ? n.Scalar() : "";
              if (v == "best") c.backend.isa = kernels::best_isa();
              else if (v == "scalar") c.backend.isa = kernels::Isa::scalar;
              else if (v == "avx2") c.backend.isa = kernels::Isa::avx2;
              else if (v == "avx512") c.backend.isa = kernels::Isa::avx512;
              else fail("'" + key + "' must be best, scalar, avx2 or avx512, got '" + v + "'");
              if (!kernels::isa_supported(c.backend.isa)) fail("'" + key + "' = " + v + " is not supported on this machine");
            }}});
  // Consistency, and what derives from the values read.
  if (c.sampling.d_min > c.sampling.d_max) fail("sampling.d_min must not exceed sampling.d_max");
  if (c.sampling.t_min > c.sampling.horizon) fail("sampling.t_min must not exceed sampling.horizon");
  if (o.pedestrian_min_offset > o.pedestrian_max_offset)
    fail("occlusion.pedestrian_min_offset must not exceed occlusion.pedestrian_max_offset");
  const auto points = static_cast<std::size_t>(std::lround(c.sampling.horizon / c.sampling.dt)) + 1;
  if (points > kernels::kMaxPoints) fail("sampling.horizon / sampling.dt gives more than 255 steps");
  c.sampling.a_max = c.vehicle.a_max, c.sampling.v_max = c.vehicle.v_max;
  c.evaluation.grid.dt = c.sampling.dt;
  c.evaluation.grid.points = points;
  c.evaluation.limits = kinematic_limits(c.vehicle);
  c.funnel.ego_half_length = 0.5 * c.vehicle.length, c.funnel.ego_half_width = 0.5 * c.vehicle.width;
  return c;
}

PlannerConfig load_planner_config_file(const std::string& path) {
  // A folder opens as an empty stream on Linux, which would read as the defaults.
  if (std::filesystem::is_directory(path)) fail("'" + path + "' is a directory, not a configuration file");
  std::ifstream f(path);
  if (!f) fail("cannot read '" + path + "'");
  std::stringstream text;
  text << f.rdbuf();
  try {
    return load_planner_config(text.str(), std::filesystem::path(path).parent_path().string());
  } catch (const InvalidInput& e) {
    throw InvalidInput(path + ": " + e.what());
  }
}

}  // namespace fastfrenet::planner
