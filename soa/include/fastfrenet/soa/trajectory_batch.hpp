#pragma once
/// \file
/// TrajectoryBatch: a set of sampled Frenet trajectories stored structure-of-arrays.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "fastfrenet/soa/aligned_column.hpp"
#include "fastfrenet/soa/schema.hpp"

namespace fastfrenet::soa {

/// How the lateral polynomial of a group is parameterised.
enum class LateralMode : std::uint8_t {
  time,        ///< d(t), t in [0, t1] (high-velocity mode).
  arc_length,  ///< d(sigma), sigma = s(t) - s0 in [0, s(t1) - s0] (low-velocity mode).
};

/// Sampled trajectories, organised as *groups* that share one longitudinal motion (t1 and s(t)), each holding a
/// run of lateral variants in consecutive *slots*. A group's slots start at a multiple of kLanePadding and are
/// padded to it, so a SIMD kernel runs its lanes across the lateral variants of one group and broadcasts
/// everything longitudinal (s(t) and the reference path at s(t)) without gathers.
///
/// The lateral polynomials live in *lateral slots*, a separate table that groups share: in time mode a lateral
/// polynomial depends only on (t1, d1), so every group with the same t1 points to the same run of lateral slots
/// (at level 5 of the reference workload, 1,600 lateral slots instead of 105,600). Group g's lane j uses lateral
/// slot group_lateral_begin[g] + j (lateral_slot() does the arithmetic).
///
/// Every per-trajectory column is indexed by slot. Padding slots (index >= group_slot_begin + group_count of their
/// group) copy the group's first lateral variant; they are evaluated but never reported: ordering and statistics
/// skip them. `slot_trajectory` maps a slot to the caller's trajectory index (position in the sample list).
///
/// Memory is O(trajectories); per-point states are not stored here (see PointStates).
struct TrajectoryBatch {
  // ---- batch-wide
  double s0 = 0.0;                 ///< Initial arc length (origin of sigma in arc-length mode).
  /// c0, c1, c2 of the time-mode lateral polynomials: they are fixed by the initial lateral state (d, d' and d''/2
  /// in the lateral variable), which all trajectories of a batch share.
  std::array<double, 3> lat_initial{};
  /// c0, c1, c2 of the arc-length-mode groups' lateral polynomials: d0, d0_s, d0_ss / 2 (lat_initial holds the
  /// time-mode ones: d0, d0_dot, d0_ddot / 2).
  std::array<double, 3> lat_initial_arc{};
  std::size_t trajectory_count = 0;  ///< Number of real (non-padding) trajectories.

  // ---- per group
  Column<double> group_t1;                       ///< End time of the polynomials, 0 < t1 <= T.
  std::array<Column<double>, 6> group_lon;       ///< s(t) = sum_k c_k t^k on [0, t1].
  Column<double> group_s1, group_v1, group_a1;   ///< Longitudinal end state at t1 (exact, used at t >= t1).
  Column<std::uint8_t> group_mode;               ///< LateralMode.
  Column<double> group_u1;                       ///< End of the lateral variable: t1, or s(t1) - s0.
  Column<std::uint32_t> group_slot_begin;        ///< First slot (multiple of kLanePadding).
  Column<std::uint32_t> group_count;             ///< Real lateral variants in the group.
  Column<std::uint32_t> group_time_index;        ///< Index of t1 in the sampling grid (or caller value).
  Column<std::uint32_t> group_lon_index;         ///< Index of the longitudinal end state in the grid.
  Column<std::uint32_t> group_lateral_begin;     ///< Lateral slot of lane 0 (multiple of kLanePadding).

  // ---- per lateral slot
  std::array<Column<double>, 3> lat;             ///< c3, c4, c5 of d(u) = sum_k c_k u^k on [0, u1] (c0..c2:
                                                 ///< lat_initial).
  Column<double> lat_d1, lat_d1_u, lat_d1_uu;    ///< Lateral end state at u1 (exact, used at u >= u1).

  // ---- per slot (parameters)
  Column<std::uint32_t> slot_group;              ///< Owning group.
  Column<std::uint32_t> slot_lat_index;          ///< Index of d1 in the sampling grid (or caller value).
  Column<std::uint32_t> slot_trajectory;         ///< Caller's trajectory index; UINT32_MAX for padding.

  // ---- per slot (results, written by the kernel)
  std::array<Column<std::int16_t>, kNumChecks> first_violation;  ///< First violating point, kNoViolation if none.
  Column<std::uint8_t> feasible;                                  ///< 1 when no check is violated.
  /// Unweighted cost terms. The kernel's terms [0, kNumKernelCostTerms) have one value per slot; the obstacle
  /// terms stay empty (size 0) unless an obstacle stage sizes them with enable_obstacle_terms(), fills them and
  /// adds their weighted sum to total_cost (writing always-zero columns cost 14 % of evaluate at 87k trajectories).
  /// Stored as float: they explain a choice, while total_cost (double) decides the order; result columns are
  /// written once per cycle and the evaluation is partly memory-bound.
  std::array<Column<float>, kNumCostTerms> cost;
  Column<double> total_cost;                                      ///< Sum of weight * term, in CostTerm order.

  std::size_t group_size() const noexcept { return group_t1.size(); }
  std::size_t lateral_size() const noexcept { return lat_d1.size(); }
  /// The lateral slot that holds slot's lateral polynomial.
  std::size_t lateral_slot(std::size_t slot) const noexcept {
    const std::size_t g = slot_group[slot];
    return group_lateral_begin[g] + (slot - group_slot_begin[g]);
  }
  /// All six lateral coefficients of a slot.
  std::array<double, 6> lateral_coefficients(std::size_t slot) const noexcept {
    const std::size_t l = lateral_slot(slot);
    const auto& c = group_mode[slot_group[slot]] == static_cast<std::uint8_t>(LateralMode::arc_length) ? lat_initial_arc
                                                                                                         : lat_initial;
    return {c[0], c[1], c[2], lat[0][l], lat[1][l], lat[2][l]};
  }
  /// The lateral end state (d, d_u, d_uu at u1) of a slot.
  std::array<double, 3> lateral_end(std::size_t slot) const noexcept {
    const std::size_t l = lateral_slot(slot);
    return {lat_d1[l], lat_d1_u[l], lat_d1_uu[l]};
  }
  std::size_t slot_size() const noexcept { return slot_group.size(); }
  bool is_padding(std::size_t slot) const noexcept { return slot_trajectory[slot] == kPaddingSlot; }

  static constexpr std::uint32_t kPaddingSlot = 0xFFFFFFFFu;

  /// Removes every group and slot (keeps the capacity, so a batch reused across cycles does not allocate).
  void clear();
  /// Reserves capacity for `groups` groups and `slots` slots.
  void reserve(std::size_t groups, std::size_t slots);
  /// Sets the layout in one step: group g gets lanes_per_group[g] lateral variants, padded to kLanePadding.
  /// Columns are resized, not cleared, so a batch reused with the same layout touches no memory here.
  /// Padding slots are marked (slot_trajectory = kPaddingSlot); the sampler assigns every real slot.
  void assign_layout(std::span<const std::uint32_t> lanes_per_group);
  /// Sizes the lateral table to `lateral_slots` (a multiple of kLanePadding); the sampler fills it and sets
  /// group_lateral_begin.
  void assign_lateral(std::size_t lateral_slots);
  /// Sizes the obstacle-term cost columns to the slots, zero-filled.
  void enable_obstacle_terms();
  bool has_obstacle_terms() const noexcept { return cost[kNumKernelCostTerms].size() == slot_size(); }
  /// Bytes held by the columns (capacity), for memory accounting.
  std::size_t bytes() const noexcept;
};

}  // namespace fastfrenet::soa
