#include "fastfrenet/simulation/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <vector>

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

/// One key of a section: how a YAML value sets it, and its current value as YAML text (nullopt: no value to write,
/// e.g. no weight policy set). The getters let planner_config_values list every key from the same table.
using Setter = std::function<void(const YAML::Node&, const std::string& key)>;
using Getter = std::function<std::optional<std::string>()>;
struct Key {
  Setter set;
  Getter get;
};
using Keys = std::vector<std::pair<std::string, Key>>;  // in the order planner.yaml documents them
using Schema = std::vector<std::pair<std::string, Keys>>;

/// Shortest text that reads back to the same double (std::to_chars), `inf` for infinity.
std::string text_of(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// A key of the document: a plain name (YAML allows maps and lists as keys, which name nothing here).
std::string name_of(const YAML::Node& key, const std::string& where) {
  if (!key.IsScalar()) fail("a key in " + where + " is not a plain name (line " + std::to_string(key.Mark().line + 1) + ")");
  return key.Scalar();
}

void apply(const YAML::Node& root, const std::string& name, const Keys& keys) {
  const YAML::Node s = root[name];
  if (!s) return;
  if (!s.IsMap()) fail("'" + name + "' must be a map of keys");
  for (const auto& kv : s) {
    const std::string key = name_of(kv.first, "'" + name + "'");
    const auto it = std::find_if(keys.begin(), keys.end(), [&](const auto& k) { return k.first == key; });
    if (it == keys.end()) {
      std::vector<std::string> names;
      for (const auto& k : keys) names.push_back(k.first);
      std::sort(names.begin(), names.end());
      std::string known;
      for (const auto& k : names) known += (known.empty() ? "" : ", ") + k;
      fail("unknown key '" + name + "." + key + "' (known: " + known + ")");
    }
    it->second.set(kv.second, name + "." + key);
  }
}

Key real(double& target, double lo, double hi, bool lo_open = false) {
  return {[&target, lo, hi, lo_open](const YAML::Node& n, const std::string& key) {
            const double v = number(n, key);
            if ((lo_open ? v <= lo : v < lo) || v > hi) {
              std::ostringstream o;
              o << "'" << key << "' = " << v << " is out of range " << (lo_open ? "(" : "[") << lo << ", " << hi << "]";
              fail(o.str());
            }
            target = v;
          },
          [&target] { return std::optional<std::string>(text_of(target)); }};
}

Key boolean(bool& target) {
  return {[&target](const YAML::Node& n, const std::string& key) {
            try {
              target = n.as<bool>();
            } catch (const YAML::Exception&) {
              fail("'" + key + "' must be true or false");
            }
          },
          [&target] { return std::optional<std::string>(target ? "true" : "false"); }};
}

template <class Int>
Key integer(Int& target, int lo, int hi) {
  return {[&target, lo, hi](const YAML::Node& n, const std::string& key) {
            const double v = number(n, key);
            if (v != std::floor(v) || v < lo || v > hi)
              fail("'" + key + "' must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                   n.Scalar());
            target = static_cast<Int>(v);
          },
          [&target] { return std::optional<std::string>(std::to_string(target)); }};
}

/// A key with named values: each (name, value) of `names`; the name read sets the value, the value written back
/// is its name.
template <class Enum>
Key choice(Enum& target, std::vector<std::pair<std::string, Enum>> names) {
  return {[&target, names](const YAML::Node& n, const std::string& key) {
            const std::string v = n.IsScalar() ? n.Scalar() : "";
            for (const auto& [name, value] : names)
              if (v == name) {
                target = value;
                return;
              }
            std::string list;
            for (std::size_t i = 0; i < names.size(); ++i)
              list += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i].first;
            fail("'" + key + "' must be " + list + ", got '" + v + "'");
          },
          [&target, names] {
            for (const auto& [name, value] : names)
              if (target == value) return std::optional<std::string>(name);
            return std::optional<std::string>();
          }};
}

/// Every section and key of the YAML configuration, bound to the fields of `c`.
Schema schema(PlannerConfig& c, const std::string& base_dir) {
  Keys weights;
  for (std::size_t k = 0; k < soa::kNumCostTerms; ++k)
    weights.emplace_back(std::string(soa::cost_term_name(static_cast<soa::CostTerm>(k))),
                         real(c.evaluation.weights.weight[k], 0.0, 1e6));
  BehaviorSettings& b = c.behavior;
  OcclusionSettings& o = c.occlusion;
  Key max_risk = real(c.funnel.max_risk, 0.0, 2.0);  // harm is at most 2; inf switches the check off
  max_risk.set = [&c, finite = max_risk.set](const YAML::Node& n, const std::string& key) {
    if (n.IsScalar() && (n.Scalar() == "inf" || n.Scalar() == ".inf"))
      c.funnel.max_risk = std::numeric_limits<double>::infinity();
    else
      finite(n, key);
  };
  Key isa = choice(c.backend.isa, {{"scalar", kernels::Isa::scalar}, {"avx2", kernels::Isa::avx2},
                                   {"avx512", kernels::Isa::avx512}, {"best", kernels::Isa::best}});
  isa.set = [&c](const YAML::Node& n, const std::string& key) {
    const std::string v = n.IsScalar() ? n.Scalar() : "";
    if (v == "best") c.backend.isa = kernels::best_isa();
    else if (v == "scalar") c.backend.isa = kernels::Isa::scalar;
    else if (v == "avx2") c.backend.isa = kernels::Isa::avx2;
    else if (v == "avx512") c.backend.isa = kernels::Isa::avx512;
    else fail("'" + key + "' must be best, scalar, avx2 or avx512, got '" + v + "'");
    if (!kernels::isa_supported(c.backend.isa)) fail("'" + key + "' = " + v + " is not supported on this machine");
  };
  Key policy{[&c, base_dir](const YAML::Node& n, const std::string& key) {
               if (!n.IsScalar() || n.Scalar().empty()) fail("'" + key + "' must be a file name");
               std::filesystem::path file(n.Scalar());
               if (file.is_relative() && !base_dir.empty()) file = std::filesystem::path(base_dir) / file;
               c.weight_adapter =
                   policy_adapter(std::make_shared<const WeightPolicy>(WeightPolicy::from_file(file.string())));
             },
             [] { return std::optional<std::string>(); }};  // a policy is code once loaded: not written back
  return {
      {"sampling",
       {{"level", integer(c.level, 0, 7)},
        {"dt", real(c.sampling.dt, 0.0, 1.0, true)},
        {"horizon", real(c.sampling.horizon, 0.0, 25.0, true)},
        {"t_min", real(c.sampling.t_min, 0.0, 25.0, true)},
        {"d_min", real(c.sampling.d_min, -20.0, 20.0)},
        {"d_max", real(c.sampling.d_max, -20.0, 20.0)},
        {"fallback_level", integer(c.fallback_level, -1, 7)},
        {"low_velocity_threshold", real(c.sampling.low_velocity_threshold, 0.0, 20.0)},
        {"low_velocity_min_arc_length", real(c.sampling.low_velocity_min_arc_length, 0.0, 100.0)},
        {"low_velocity_end_in_arc_length", boolean(c.sampling.low_velocity_end_in_arc_length)}}},
      {"weights", weights},
      {"vehicle",
       {{"length", real(c.vehicle.length, 0.0, 30.0, true)},
        {"width", real(c.vehicle.width, 0.0, 5.0, true)},
        {"a", real(c.vehicle.a, 0.0, 10.0, true)},
        {"b", real(c.vehicle.b, 0.0, 10.0, true)},
        {"a_max", real(c.vehicle.a_max, 0.0, 30.0, true)},
        {"v_switch", real(c.vehicle.v_switch, 0.0, 100.0, true)},
        {"v_max", real(c.vehicle.v_max, 0.0, 100.0, true)},
        {"delta_max", real(c.vehicle.delta_max, 0.0, 1.5, true)},
        {"steering_rate_max", real(c.vehicle.steering_rate_max, 0.0, 10.0, true)}}},
      {"behaviour",
       {{"default_speed", real(c.default_speed, 0.0, 100.0)},
        {"time_limit_factor", real(c.time_limit_factor, 1.0, 100.0)},
        {"max_steps", integer(c.max_steps, 1, 1000000)},
        {"replan_interval", integer(c.replan_interval, 1, 100)},
        {"tracking", choice(c.tracking, {{"perfect", PlannerConfig::Tracking::perfect},
                                         {"single_track", PlannerConfig::Tracking::single_track}})},
        {"time_gap", real(b.time_gap, 0.0, 10.0)},
        {"late_time_gap", real(b.late_time_gap, 0.0, 10.0)},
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
        {"goal_aim_fraction", real(b.goal_aim_fraction, 0.0, 1.0)},
        {"goal_hold_margin", real(b.goal_hold_margin, 0.0, 100.0)},
        {"goal_early_lead", real(b.goal_early_lead, 0.0, 60.0)},
        {"curve_offset", boolean(b.curve_offset)},
        {"curve_offset_max", real(b.curve_offset_max, 0.0, 5.0)},
        {"lateral_acceleration_max", real(b.lateral_acceleration_max, 0.0, 20.0)},
        {"curve_rate_share", real(b.curve_rate_share, 0.0, 10.0, true)},
        {"goal_approach_time", real(b.goal_approach_time, 0.0, 60.0)},
        {"goal_approach_min_distance", real(b.goal_approach_min_distance, 0.0, 1000.0)},
        {"goal_velocity_preview", real(b.goal_velocity_preview, 0.0, 30.0)},
        {"curve_preview", real(b.curve_preview, 0.0, 30.0)},
        {"route_candidates", integer(c.route_candidates, 1, 10)},
        {"route_choice_hold", real(c.route_choice_hold, 0.0, 600.0)},
        {"route_replan_offset", real(c.route_replan_offset, 0.0, 100.0, true)},
        {"lane_change_time", real(c.lane_change_time, 0.0, 60.0)}}},
      {"reference",
       {{"fit_tolerance", real(c.fit.tolerance, 0.0, 10.0, true)},
        {"knot_spacing", real(c.fit.knot_spacing, 0.0, 100.0, true)},
        {"spacing", real(c.fit.spacing, 0.0, 10.0, true)},
        {"fit_to_road", boolean(c.fit_to_road)},
        {"road_clearance", real(c.road_fit.clearance, 0.0, 2.0)},
        {"road_max_shift", real(c.road_fit.max_shift, 0.05, 5.0)}}},
      {"funnel",
       {{"least_infeasible_fallback", boolean(c.funnel.least_infeasible_fallback)},
        {"chunk", integer(c.funnel.chunk, 1, 4096)},
        {"collision_margin", real(c.funnel.collision_margin, 0.0, 10.0)},
        {"emergency_deceleration", real(c.emergency_deceleration, 0.0, 30.0)},
        {"best_first", boolean(c.best_first)},
        {"prefer_goal_reaching", boolean(c.prefer_goal_reaching)},
        {"safe_infeasible_fallback", boolean(c.safe_infeasible_fallback)},
        {"relaxed_goal_reaching", boolean(c.relaxed_goal_reaching)},
        {"max_risk", max_risk}}},
      {"uncertainty",
       {{"sigma0", real(c.uncertainty.sigma0, 0.0, 100.0, true)},
        {"growth", real(c.uncertainty.growth, 0.0, 100.0)},
        {"lateral_ratio", real(c.uncertainty.lateral_ratio, 0.0, 100.0, true)},
        {"prediction", choice(c.prediction, {{"recorded", PredictionSource::recorded},
                                             {"present", PredictionSource::present}})}}},
      {"occlusion",
       {{"enabled", boolean(o.enabled)},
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
        {"margin", real(o.margin, 0.0, 20.0)}}},
      {"adaptation", {{"policy", policy}}},
      {"backend",
       {{"precision", choice(c.backend.precision, {{"float", kernels::Precision::float32},
                                                   {"double", kernels::Precision::float64}})},
        {"isa", isa}}},
  };
}

}  // namespace

namespace {

PlannerConfig load_document(std::string_view text, const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    fail(std::string("not valid YAML: ") + e.what());
  }
  PlannerConfig c = PlannerConfig::defaults();
  if (root.IsNull()) return c;
  if (!root.IsMap()) fail("the document must be a map of sections");
  const Schema keys = schema(c, base_dir);
  for (const auto& kv : root) {
    const std::string name = name_of(kv.first, "the document");
    if (std::none_of(keys.begin(), keys.end(), [&](const auto& sec) { return sec.first == name; })) {
      std::string known;
      for (const auto& sec : keys) known += (known.empty() ? "" : ", ") + sec.first;
      fail("unknown section '" + name + "' (known: " + known + ")");
    }
  }
  for (const auto& [name, section_keys] : keys) apply(root, name, section_keys);
  OcclusionSettings& o = c.occlusion;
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

}  // namespace

PlannerConfig load_planner_config(std::string_view text, const std::string& base_dir) {
  try {
    return load_document(text, base_dir);
  } catch (const YAML::Exception& e) {  // what the checks above do not name yet: still an error, not a crash
    fail(std::string("malformed document: ") + e.what());
  }
}

std::vector<std::pair<std::string, std::string>> planner_config_values(const PlannerConfig& config) {
  PlannerConfig c = config;  // the schema binds to a configuration it may write; this one it only reads
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [name, keys] : schema(c, {}))
    for (const auto& [key, k] : keys)
      if (const auto v = k.get()) out.emplace_back(name + "." + key, *v);
  return out;
}

std::string planner_config_to_yaml(const PlannerConfig& config) {
  std::string out, section;
  for (const auto& [key, value] : planner_config_values(config)) {
    const auto dot = key.find('.');
    if (key.substr(0, dot) != section) section = key.substr(0, dot), out += section + ":\n";
    out += "  " + key.substr(dot + 1) + ": " + value + "\n";
  }
  return out;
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
