#pragma once
/// \file
/// Raw column pointers of a TrajectoryBatch, as the per-ISA kernels see it. The ISA translation units only touch
/// these plain pointers (and their own target-namespace code), so no inline library code is compiled there with
/// wider-ISA flags and then shared with baseline code by the linker.

#include <array>
#include <cstdint>
#include <vector>

#include "fastfrenet/kernels/obstacle_counters.hpp"
#include "fastfrenet/kernels/types.hpp"
#include "fastfrenet/soa/point_states.hpp"
#include "fastfrenet/soa/trajectory_batch.hpp"

namespace fastfrenet::kernels {

struct BatchPointers {
  double s0;
  std::array<double, 3> lat_initial;      ///< c0, c1, c2 shared by the time-mode lateral polynomials
  std::array<double, 3> lat_initial_arc;  ///< ... and by the arc-length-mode ones
  const double* group_t1;
  std::array<const double*, 6> group_lon;
  const double *group_s1, *group_v1, *group_a1, *group_u1;
  const std::uint8_t* group_mode;
  const std::uint32_t *group_slot_begin, *group_count, *group_lateral_begin;
  const std::uint32_t* slot_group;  ///< per slot: its group (padding slots included)
  std::size_t group_size;           ///< the batch's number of groups (a range of them may pair past its end)
  std::array<const double*, 3> lat;  ///< c3, c4, c5 per lateral slot
  const double *lat_d1, *lat_d1_u, *lat_d1_uu;
  std::array<std::int16_t*, soa::kNumChecks> first_violation;
  std::uint8_t* feasible;
  std::array<float*, soa::kNumCostTerms> cost;
  double* total_cost;
};

/// Where evaluate_states puts per-point states: row_of_slot[slot] >= 0 selects the PointStates row.
struct PointSink {
  soa::PointStates* states;
  const std::uint32_t* slots;  ///< the requested slots, ascending
  const std::int32_t* rows;    ///< rows[k]: the PointStates row of slots[k]
  std::size_t count;
  std::uint32_t quantities = ~0u;  ///< bit q set: keep soa::PointQuantity q
  /// The row of `slot`, or -1 when it was not requested (binary search: once per vector of lanes).
  std::int32_t row(std::size_t slot) const noexcept {
    std::size_t lo = 0, hi = count;
    while (lo < hi) {
      const std::size_t mid = (lo + hi) / 2;
      if (slots[mid] < slot) lo = mid + 1;
      else hi = mid;
    }
    return lo < count && slots[lo] == slot ? rows[lo] : -1;
  }
};

BatchPointers batch_pointers(soa::TrajectoryBatch& batch);

/// Plain pointers of CollisionScreenDisks and the ego's radii (what the per-ISA screen sees).
struct ScreenPointers {
  const std::uint32_t *outer_begin, *inner_begin;
  const double *outer_x, *outer_y, *outer_r, *inner_x, *inner_y, *inner_r;
  const std::uint32_t* inner_prev;  ///< per inner disk: the same disk at the step before, or kNoPreviousDisk; null: none
  std::size_t intervals, steps;
  double half_length, half_width;  ///< the ego box (half_length >= half_width)
  std::uint8_t* verdict;
  std::uint32_t owners;                            ///< 0: no owners known
  const std::uint32_t *outer_owner, *inner_owner;  ///< null without owners
  const struct OwnerBoxes* boxes = nullptr;        ///< built once per call (host), or null: each block builds them
};

/// Plain pointers of a prepared ObstacleSteps and the obstacle stage's settings (what the per-ISA code sees).
struct ObstaclePointers {
  std::size_t obstacles, steps;
  const double *x, *y, *cov_xx, *cov_xy, *cov_yy, *inv_xx, *inv_xy, *inv_yy, *reach;
  const std::uint8_t* present;
  double half_length, half_width, min_distance, min_mahalanobis;
  double weights[3];  ///< collision_probability, distance_to_obstacles, mahalanobis
  bool terms[3];      ///< which of them to integrate (the others stay 0)
  bool skip_infeasible;
  const ScreenPointers* screen;  ///< the collision screen in the same pass, or null
  ObstacleStageCounters* counters = nullptr;  ///< work counts (profiling, one thread), or null
  const struct OwnerBoxes* boxes = nullptr;   ///< built once per call (host), or null: each block builds them
  /// When set (ObstacleStage), a kernel call's [g0, g1) index this ascending list of groups, not the batch's groups
  /// themselves, and only the vectors (slots [k W, (k + 1) W) for the kernel's lane width W) whose `vectors[k]` is
  /// nonzero run.
  const std::uint32_t* groups = nullptr;
  const std::uint8_t* vectors = nullptr;
  /// With a screen (ObstacleStage): per slot, nonzero where its terms are wanted. A vector with no such lane that
  /// the screen leaves (not proven colliding) stops after the screen: its proven lanes are final (total cost and
  /// terms +inf, verdict hit), the others keep the kernel's cost, terms 0 and verdict unknown, and
  /// `screened_only[k]` is set. Null: every vector runs its terms.
  const std::uint8_t* want_terms = nullptr;
  std::uint8_t* screened_only = nullptr;
};


struct ObstacleSteps;
struct ObstacleCostSettings;
struct CollisionScreenDisks;
enum class ScreenVerdict : std::uint8_t;

/// The validated plain pointers of a collision screen (disks on the time grid, the ego's half sizes); `verdict` is
/// sized to the batch's slots, set to unknown, and written through ScreenPointers::verdict.
ScreenPointers screen_pointers(const soa::TrajectoryBatch& batch, const EvaluationSettings& settings,
                               const CollisionScreenDisks& disks, double half_length, double half_width,
                               std::vector<ScreenVerdict>& verdict);

/// The validated plain pointers of an obstacle stage (the checks of evaluate_obstacle_costs, for every backend: the
/// CUDA one included); `screen` is left null, `with_screen` only sets skip_infeasible as the screen needs.
ObstaclePointers obstacle_pointers(const soa::TrajectoryBatch& batch, const ReferencePathView& path,
                                   const EvaluationSettings& settings, const ObstacleSteps& obstacles,
                                   const ObstacleCostSettings& cs, bool with_screen);

/// Signature of one instantiation of the fused kernel over groups [g0, g1).
using GroupKernel = void (*)(const BatchPointers&, const ReferencePathView&, const EvaluationSettings&,
                             const PointSink*, std::size_t g0, std::size_t g1);

}  // namespace fastfrenet::kernels
