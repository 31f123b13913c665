#pragma once
/// \file
/// The names of the per-trajectory result columns: feasibility checks and cost terms.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace fastfrenet::soa {

/// Kinematic and geometric checks. Each reports the first violating point index (or kNoViolation).
enum class Check : std::uint8_t {
  frenet_validity,  ///< s(t) leaves the reference path, 1 - kappa_r d <= 0 (beyond the centre of curvature), or a
                    ///< lateral move is requested over a vanishing arc length in low-velocity mode.
  acceleration,     ///< -a_max <= a <= a_permissible(v) (v_switch rule).
  curvature,        ///< |kappa| <= kappa_max = tan(delta_max) / L.
  curvature_rate,   ///< |dkappa/dt| <= kappa_dot_max (backward difference).
  yaw_rate,         ///< |dpsi/dt| = |v kappa| <= kappa_max v.
};
inline constexpr std::size_t kNumChecks = 5;
inline constexpr std::int16_t kNoViolation = -1;

constexpr std::string_view check_name(Check c) noexcept {
  constexpr std::array<std::string_view, kNumChecks> names = {"frenet_validity", "acceleration", "curvature",
                                                             "curvature_rate", "yaw_rate"};
  return names[static_cast<std::size_t>(c)];
}

/// Cost terms of the paper's table "Implemented cost functions". The obstacle terms are computed by the
/// evaluation funnel's obstacle stage (they stay 0 when no obstacle is given); the kernel computes the others.
enum class CostTerm : std::uint8_t {
  acceleration,           ///< int_0^T a^2 dt (trapezoid over the points).
  jerk,                   ///< int_0^T (da/dt)^2 dt (backward differences of the Cartesian acceleration).
  lateral_jerk,           ///< int_0^t1 (d''')^2 dt, closed form (time mode); finite differences in low-velocity mode.
  longitudinal_jerk,      ///< int_0^t1 (s''')^2 dt, closed form.
  velocity_offset,        ///< int_0^T |v - v_des| dt + (v(T) - v_des)^2.
  distance_to_reference,  ///< int_0^T (d - d_des)^2 dt (d_des: CostWeights::desired_offset, default 0).
  collision_probability,  ///< obstacle term (evaluation funnel).
  distance_to_obstacles,  ///< obstacle term (evaluation funnel).
  mahalanobis,            ///< obstacle term (evaluation funnel).
};
inline constexpr std::size_t kNumCostTerms = 9;
/// Terms [0, kNumKernelCostTerms) are computed by the trajectory kernel.
inline constexpr std::size_t kNumKernelCostTerms = 6;

constexpr std::string_view cost_term_name(CostTerm c) noexcept {
  constexpr std::array<std::string_view, kNumCostTerms> names = {
      "acceleration",          "jerk",          "lateral_jerk", "longitudinal_jerk", "velocity_offset",
      "distance_to_reference", "collision_probability", "distance_to_obstacles", "mahalanobis"};
  return names[static_cast<std::size_t>(c)];
}

/// Per-point quantities a fused kernel can keep on request (PointStates).
enum class PointQuantity : std::uint8_t {
  s, s_dot, s_ddot, d, d_dot, d_ddot, x, y, heading, curvature, curvature_rate, velocity, acceleration, yaw_rate
};
inline constexpr std::size_t kNumPointQuantities = 14;

constexpr std::string_view point_quantity_name(PointQuantity q) noexcept {
  constexpr std::array<std::string_view, kNumPointQuantities> names = {
      "s", "s_dot", "s_ddot", "d", "d_dot", "d_ddot", "x", "y", "heading", "curvature", "curvature_rate", "velocity",
      "acceleration", "yaw_rate"};
  return names[static_cast<std::size_t>(q)];
}

}  // namespace fastfrenet::soa
