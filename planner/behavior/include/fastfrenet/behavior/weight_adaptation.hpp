#pragma once
/// \file
/// Weight adaptation (paper module M6): the cost weights set anew in every planning cycle from the situation, as
/// the paper's reinforcement-learning agent does. The planner computes a fixed vector of situation features per
/// cycle and hands it, with the configured weights, to an adapter that may change them for that cycle. Two ways
/// to adapt:
///  - any callable (`WeightAdapter`), e.g. a learning loop that owns its policy;
///  - a trained feed-forward policy read from a YAML file (`WeightPolicy`): dense layers with tanh or linear
///    activations map the features to one output per adapted cost term, and that term's weight becomes
///    base x exp(clamp(output, +-log(max_factor))). Train it anywhere (the features are documented below, in
///    this order), export the layers, and the C++ planner runs it with no further dependency.

#include <array>
#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fastfrenet/kernels/types.hpp"

namespace fastfrenet::planner {

/// What the adapter observes in one planning cycle, each value scaled to about [-1, 1] (clamped).
struct SituationFeatures {
  enum Index : std::size_t {
    ego_speed,         ///< v / v_max
    target_speed,      ///< the behaviour planner's target / v_max
    ego_acceleration,  ///< a / a_max
    lateral_offset,    ///< d / 3.5 m
    leader_gap,        ///< bumper-to-bumper gap to the leader / 50 m (1 without a leader)
    closing_speed,     ///< (v - v_leader) / 10 m/s (0 without a leader)
    nearest_obstacle,  ///< centre distance to the nearest predicted road user now / 50 m (1 without one)
    obstacles_near,    ///< predicted road users within 30 m now / 10
    phantoms,          ///< phantom road users (occlusion-aware planning) / 5
    last_optimal,      ///< 1 when the previous cycle found an optimal trajectory, else 0 (1 in the first cycle)
    count
  };
  std::array<double, count> values{};
  double operator[](Index i) const noexcept { return values[i]; }
  /// The names, in order (the policy file lists them to be checked against).
  static std::span<const std::string_view> names() noexcept;
};

/// Called once per cycle before sampling: may change `weights` (the configured ones on entry) for this cycle.
using WeightAdapter = std::function<void(const SituationFeatures& features, kernels::CostWeights& weights)>;

class WeightPolicy {
 public:
  struct Layer {
    std::size_t inputs = 0, outputs = 0;
    std::vector<double> weights;  ///< row-major, outputs x inputs
    std::vector<double> bias;     ///< outputs
    bool tanh = true;             ///< else linear
  };
  /// Checks the shapes (the first layer takes SituationFeatures::count inputs, each layer the previous one's
  /// outputs, the last gives one output per term), finite numbers and max_factor >= 1; InvalidInput names what
  /// is wrong.
  WeightPolicy(std::vector<Layer> layers, std::vector<soa::CostTerm> outputs, double max_factor);
  /// Reads a policy file:
  ///   inputs: [ego_speed, target_speed, ...]       # must be SituationFeatures::names(), in order
  ///   outputs: [collision_probability, velocity_offset]   # cost term names
  ///   max_factor: 10
  ///   layers:
  ///     - {weights: [[...], ...], bias: [...], activation: tanh}   # rows: the layer's outputs
  ///     - {weights: [[...], ...], bias: [...], activation: linear}
  static WeightPolicy from_yaml(std::string_view text);
  static WeightPolicy from_file(const std::string& path);

  /// The policy's outputs (before the exp) for these features.
  std::vector<double> outputs(const SituationFeatures& features) const;
  /// weights[term] *= exp(clamp(output, -log(max_factor), log(max_factor))) for each output term.
  void adapt(const SituationFeatures& features, kernels::CostWeights& weights) const;
  std::span<const soa::CostTerm> terms() const noexcept { return terms_; }

 private:
  std::vector<Layer> layers_;
  std::vector<soa::CostTerm> terms_;
  double log_max_ = 0.0;
};

/// The adapter that runs `policy` (shared: one policy serves every planner and thread).
WeightAdapter policy_adapter(std::shared_ptr<const WeightPolicy> policy);

}  // namespace fastfrenet::planner
