#include "fastfrenet/behavior/weight_adaptation.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "fastfrenet/kernels/errors.hpp"

namespace fastfrenet::planner {
namespace {

[[noreturn]] void fail(const std::string& message) { throw InvalidInput("weight policy: " + message); }

double finite(const YAML::Node& n, const std::string& where) {
  try {
    const double v = n.as<double>();
    if (std::isfinite(v)) return v;
  } catch (const YAML::Exception&) {
  }
  fail(where + " must be a finite number");
}

std::vector<std::string> strings(const YAML::Node& n, const std::string& key) {
  if (!n || !n.IsSequence()) fail("'" + key + "' must be a list of names");
  std::vector<std::string> out;
  for (const auto& v : n) {
    if (!v.IsScalar()) fail("'" + key + "' must be a list of names");
    out.push_back(v.Scalar());
  }
  return out;
}

}  // namespace

std::span<const std::string_view> SituationFeatures::names() noexcept {
  static constexpr std::array<std::string_view, count> kNames = {
      "ego_speed",        "target_speed",   "ego_acceleration", "lateral_offset", "leader_gap",
      "closing_speed",    "nearest_obstacle", "obstacles_near", "phantoms",       "last_optimal"};
  return kNames;
}

WeightPolicy::WeightPolicy(std::vector<Layer> layers, std::vector<soa::CostTerm> outputs, double max_factor)
    : layers_(std::move(layers)), terms_(std::move(outputs)) {
  if (layers_.empty()) fail("needs at least one layer");
  if (terms_.empty()) fail("needs at least one output term");
  if (!(std::isfinite(max_factor) && max_factor >= 1.0)) fail("max_factor must be >= 1");
  log_max_ = std::log(max_factor);
  std::size_t inputs = SituationFeatures::count;
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    const Layer& L = layers_[l];
    const std::string name = "layer " + std::to_string(l + 1);
    if (L.inputs != inputs)
      fail(name + " takes " + std::to_string(L.inputs) + " inputs, the previous stage gives " + std::to_string(inputs));
    if (L.outputs == 0 || L.weights.size() != L.inputs * L.outputs || L.bias.size() != L.outputs)
      fail(name + ": weights must be " + std::to_string(L.outputs) + " x " + std::to_string(L.inputs) + " with " +
           std::to_string(L.outputs) + " biases");
    if (!std::all_of(L.weights.begin(), L.weights.end(), [](double v) { return std::isfinite(v); }) ||
        !std::all_of(L.bias.begin(), L.bias.end(), [](double v) { return std::isfinite(v); }))
      fail(name + " has a number that is not finite");
    inputs = L.outputs;
  }
  if (inputs != terms_.size())
    fail("the last layer gives " + std::to_string(inputs) + " outputs for " + std::to_string(terms_.size()) + " terms");
}

namespace {

WeightPolicy policy_from_yaml(std::string_view text) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    fail(std::string("not valid YAML: ") + e.what());
  }
  if (!root.IsMap()) fail("the document must be a map (inputs, outputs, max_factor, layers)");
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) fail("a key of the document is not a plain name");
    const std::string key = kv.first.Scalar();
    if (key != "inputs" && key != "outputs" && key != "max_factor" && key != "layers")
      fail("unknown key '" + key + "' (known: inputs, outputs, max_factor, layers)");
  }
  const auto inputs = strings(root["inputs"], "inputs");
  const auto names = SituationFeatures::names();
  if (inputs.size() != names.size() || !std::equal(inputs.begin(), inputs.end(), names.begin()))
    fail("'inputs' must list the situation features in order: ego_speed, target_speed, ego_acceleration, "
         "lateral_offset, leader_gap, closing_speed, nearest_obstacle, obstacles_near, phantoms, last_optimal");
  std::vector<soa::CostTerm> terms;
  for (const std::string& t : strings(root["outputs"], "outputs")) {
    bool found = false;
    for (std::size_t k = 0; k < soa::kNumCostTerms && !found; ++k)
      if (soa::cost_term_name(static_cast<soa::CostTerm>(k)) == t) terms.push_back(static_cast<soa::CostTerm>(k)), found = true;
    if (!found) fail("unknown cost term '" + t + "' in 'outputs'");
  }
  const double max_factor = root["max_factor"] ? finite(root["max_factor"], "'max_factor'") : 10.0;
  const YAML::Node layers = root["layers"];
  if (!layers || !layers.IsSequence()) fail("'layers' must be a list");
  std::vector<WeightPolicy::Layer> out;
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const YAML::Node n = layers[l];
    const std::string where = "layer " + std::to_string(l + 1);
    if (!n.IsMap() || !n["weights"] || !n["weights"].IsSequence() || !n["bias"] || !n["bias"].IsSequence())
      fail(where + " needs 'weights' (a list of rows) and 'bias'");
    WeightPolicy::Layer L;
    L.outputs = n["weights"].size();
    for (std::size_t r = 0; r < L.outputs; ++r) {
      const YAML::Node row = n["weights"][r];
      if (!row.IsSequence()) fail(where + ": row " + std::to_string(r + 1) + " is not a list");
      if (r == 0) L.inputs = row.size();
      if (row.size() != L.inputs) fail(where + ": rows of different lengths");
      for (const auto& v : row) L.weights.push_back(finite(v, where + " weights"));
    }
    for (const auto& v : n["bias"]) L.bias.push_back(finite(v, where + " bias"));
    if (n["activation"] && !n["activation"].IsScalar()) fail(where + ": activation must be tanh or linear");
    const std::string act = n["activation"] ? n["activation"].Scalar() : "tanh";
    if (act != "tanh" && act != "linear") fail(where + ": activation must be tanh or linear, got '" + act + "'");
    L.tanh = act == "tanh";
    out.push_back(std::move(L));
  }
  return WeightPolicy(std::move(out), std::move(terms), max_factor);
}

}  // namespace

WeightPolicy WeightPolicy::from_yaml(std::string_view text) {
  try {
    return policy_from_yaml(text);
  } catch (const YAML::Exception& e) {  // what the checks above do not name yet: still an error, not a crash
    fail(std::string("malformed document: ") + e.what());
  }
}

WeightPolicy WeightPolicy::from_file(const std::string& path) {
  std::ifstream f(path);
  if (!f) fail("cannot read '" + path + "'");
  std::stringstream text;
  text << f.rdbuf();
  try {
    return from_yaml(text.str());
  } catch (const InvalidInput& e) {
    throw InvalidInput(path + ": " + e.what());
  }
}

std::vector<double> WeightPolicy::outputs(const SituationFeatures& features) const {
  std::vector<double> x(features.values.begin(), features.values.end()), y;
  for (const Layer& L : layers_) {
    y.assign(L.outputs, 0.0);
    for (std::size_t r = 0; r < L.outputs; ++r) {
      double v = L.bias[r];
      for (std::size_t c = 0; c < L.inputs; ++c) v += L.weights[r * L.inputs + c] * x[c];
      y[r] = L.tanh ? std::tanh(v) : v;
    }
    x.swap(y);
  }
  return x;
}

void WeightPolicy::adapt(const SituationFeatures& features, kernels::CostWeights& weights) const {
  const std::vector<double> out = outputs(features);
  for (std::size_t k = 0; k < terms_.size(); ++k) weights[terms_[k]] *= std::exp(std::clamp(out[k], -log_max_, log_max_));
}

WeightAdapter policy_adapter(std::shared_ptr<const WeightPolicy> policy) {
  if (!policy) throw InvalidInput("weight policy: none given");
  return [policy](const SituationFeatures& f, kernels::CostWeights& w) { policy->adapt(f, w); };
}

}  // namespace fastfrenet::planner
