#pragma once
/// \file
/// The obstacle stage of the evaluation: predicted obstacles per time step (structure-of-arrays, prepared once per
/// planning cycle and shared by all trajectories) and the batch kernel that adds the obstacle cost terms.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "fastfrenet/kernels/executor.hpp"
#include "fastfrenet/kernels/obstacle_counters.hpp"
#include "fastfrenet/kernels/types.hpp"
#include "fastfrenet/soa/trajectory_batch.hpp"

namespace fastfrenet::kernels {

/// Gaussian position predictions of K obstacles on the planner's time grid (step i at t = i dt), obstacle-major:
/// value (o, i) is at index o * steps + i. An obstacle without a prediction at a step (not yet appeared, already
/// gone) has present = 0 there and counts nowhere. Fill the raw columns (resize() first), then prepare().
struct ObstacleSteps {
  std::size_t obstacles = 0, steps = 0;
  std::vector<double> x, y;                   ///< mean position (m)
  std::vector<double> cov_xx, cov_xy, cov_yy;  ///< position covariance (m^2)
  std::vector<std::uint8_t> present;
  /// Optional: the caller's id per obstacle, used in error messages (the index when empty).
  std::vector<std::int64_t> ids;
  // Derived by prepare():
  std::vector<double> inv_xx, inv_xy, inv_yy;  ///< inverse covariance
  std::vector<double> reach;                   ///< kCullSigmas x the largest standard deviation (m)

  /// Sizes every column for `obstacle_count` obstacles x `step_count` steps (present = 0 everywhere).
  void resize(std::size_t obstacle_count, std::size_t step_count);
  std::size_t index(std::size_t obstacle, std::size_t step) const noexcept { return obstacle * steps + step; }
  /// Sets obstacle o at step i (present = 1).
  void set(std::size_t o, std::size_t i, double mean_x, double mean_y, double cxx, double cxy, double cyy);
  /// Validates every present entry (finite mean and covariance, covariance symmetric positive definite with
  /// eigenvalues >= 1e-8 m^2) and computes the derived columns. Throws InvalidInput naming the obstacle (its id,
  /// or its index without ids) and the step (the peer crashes on NaN predictions).
  void prepare();
  bool prepared() const noexcept { return inv_xx.size() == x.size() && !x.empty(); }
};

/// Ego shape and the floors that keep the obstacle terms finite.
struct ObstacleCostSettings {
  double ego_half_length = 2.25;   ///< m; the ego rectangle is centred on the planned (x, y)
  double ego_half_width = 0.9;     ///< m
  double min_distance = 0.5;       ///< m, floor of the centre distance in the inverse-squared-distance term
  double min_mahalanobis = 0.1;    ///< floor of d_M in the Mahalanobis term
  /// Skip the obstacle terms of vectors of trajectories that are all infeasible (their order is decided by
  /// feasibility; the peer computes every cost of every trajectory).
  bool skip_infeasible = true;
  /// Also integrate the terms whose weight is 0 (for inspection; they do not change any cost). Off by default:
  /// a zero-weight term's column reads 0.
  bool all_terms = false;
};

/// Conservative disks of a collision check, for the screen below. Per interval [t_i, t_{i+1}] (CSR: entries
/// [outer_begin[i], outer_begin[i + 1])) disks that contain everything the obstacles sweep in it; per step i
/// (inner_begin) disks that lie inside an obstacle's occupancy at t_i.
struct CollisionScreenDisks {
  std::vector<std::uint32_t> outer_begin, inner_begin;
  std::vector<double> outer_x, outer_y, outer_r, inner_x, inner_y, inner_r;
  /// Optional: the obstacle (0 .. owners - 1) each disk belongs to, with one obstacle's disks of a step (interval)
  /// next to each other. The stage then skips whole obstacles far from a group of trajectories; without owners
  /// (empty) it tests every disk.
  std::uint32_t owners = 0;
  std::vector<std::uint32_t> outer_owner, inner_owner;
  /// Optional (empty: none): per inner disk of step i >= 1, the index of the same disk at step i - 1 (inside the
  /// piece of the same obstacle whose hull with this disk's piece is what the interval [i - 1, i] sweeps), or
  /// kNoPreviousDisk. The screen then also proves collisions between two steps: the capsule around the two
  /// centres (radius: the smaller of the two) lies in the obstacle's sweep.
  std::vector<std::uint32_t> inner_prev;
};

/// Verdict of the collision screen per slot, exact about the collision check's yes/no where it is not `unknown`.
enum class ScreenVerdict : std::uint8_t {
  clear = 0,    ///< no interval's disks come near: the check finds no collision
  hit = 1,      ///< at some step the ego's capsule meets an obstacle's inner disk (or in some interval the capsule
                ///< inside the ego's sweep meets the one inside an obstacle's, inner_prev): it collides
  unknown = 2,  ///< neither: the exact check decides
};

/// Adds the obstacle cost terms (soa::CostTerm::collision_probability, distance_to_obstacles, mahalanobis) of
/// every trajectory of `batch`, after evaluate() ran on it:
///   collision_probability = sum_o int_0^T P(obstacle o's position inside the ego rectangle at t) dt
///   distance_to_obstacles = sum_o int_0^T 1 / max(|p(t) - mu_o(t)|, min_distance)^2 dt
///   mahalanobis           = sum_o int_0^T (1 - t/T) / max(d_M(p(t), mu_o(t), cov_o(t)), min_mahalanobis) dt
/// (trapezoid rule on the time grid, steps where the obstacle is absent contribute nothing), writes them into the
/// batch's obstacle-term columns (sized here) and adds weight x term to total_cost. Call it once per evaluate().
/// The same lane-generic code runs for every backend (kernels/obstacle_stage.hpp). Throws InvalidInput when the
/// obstacles are not prepared or their step count differs from the time grid's.
///
/// With `screen` (the collision check's disks) the collision screen runs in the same pass and writes `verdict`
/// (as screen_collisions): trajectories it proves colliding get total_cost = +inf, so the ordering puts them after
/// every other feasible candidate (the funnel would reject them anyway), and their obstacle terms read +inf (once
/// every lane of a vector is proven colliding they are no longer integrated). Pass the verdicts to the funnel
/// (FunnelWorld).
void evaluate_obstacle_costs(soa::TrajectoryBatch& batch, const ReferencePathView& path,
                             const EvaluationSettings& settings, const ObstacleSteps& obstacles,
                             const ObstacleCostSettings& cost_settings, Backend backend,
                             const Executor* executor = nullptr, const CollisionScreenDisks* screen = nullptr,
                             std::vector<ScreenVerdict>* verdict = nullptr);

/// The obstacle stage in parts: the trajectories a search asks for, when it asks (planner::run_funnel_best_first
/// needs the exact costs of the cheapest candidates only, and the kernel's total_cost is a lower bound of the
/// rest: the obstacle terms are >= 0). begin() does what evaluate_obstacle_costs does before its pass (the same
/// validation, zero-filled term columns, every verdict `unknown`, the obstacles' boxes); evaluate_slots() runs that
/// pass over the vectors (vector_slots() slots: the backend's lane width) that hold the slots asked for and are
/// not final yet. With a screen, a vector whose slots asked for (and companions) the screen all proves colliding
/// stops there: those slots are final (+inf, verdict hit) and its other slots are not (at level 2 with obstacles
/// ahead nearly all the cheapest candidates are proven collisions, spread over half the batch's vectors, whose
/// terms no choice needs). A final slot holds exactly what evaluate_obstacle_costs writes (the same code over the
/// same vectors); the others keep the kernel's total_cost, terms 0 and verdict unknown. (Per vector, not per
/// group: the cheap candidates a search wants are spread, and at level 2 a group's 10 trajectories fill two AVX2
/// float vectors of which the search needs one.) The batch, path, settings, obstacles, screen
/// disks and verdict vector must outlive the stage's use; begin() again starts over (a stage reused across cycles
/// does not allocate once warm).
class ObstacleStage {
 public:
  ObstacleStage();
  ~ObstacleStage();
  ObstacleStage(ObstacleStage&&) noexcept;
  ObstacleStage& operator=(ObstacleStage&&) noexcept;

  /// Throws InvalidInput as evaluate_obstacle_costs does. `counters` (one thread only): work counts.
  void begin(soa::TrajectoryBatch& batch, const ReferencePathView& path, const EvaluationSettings& settings,
             const ObstacleSteps& obstacles, const ObstacleCostSettings& cost_settings, Backend backend,
             const Executor* executor = nullptr, const CollisionScreenDisks* screen = nullptr,
             std::vector<ScreenVerdict>* verdict = nullptr, ObstacleStageCounters* counters = nullptr);
  /// Makes every slot of `slots` final (any order, repeats allowed), and runs the other vectors of their groups
  /// that hold a feasible slot, not final, whose total_cost (before this stage: the kernel's, a lower bound) is
  /// below `companion_bound` (a group's table and obstacle lists are built once per call: a search passes the bound
  /// of the candidates it is likely to want next, so that it does not come back to the group for them); those
  /// companions are asked for too. `ran` (optional) receives every slot that became final now (padding and
  /// infeasible slots of the vectors that ran included). Throws InvalidInput for a slot outside the batch or before
  /// begin().
  void evaluate_slots(std::span<const std::uint32_t> slots, std::vector<std::uint32_t>* ran = nullptr,
                      double companion_bound = -std::numeric_limits<double>::infinity());
  /// Runs every vector that is not final: the batch then holds what evaluate_obstacle_costs gives.
  void evaluate_rest();
  /// Whether `slot` is final: its vector ran its terms, or its screen proved the slot colliding (or nothing needs a
  /// pass: no obstacles and no screen).
  bool evaluated(std::uint32_t slot) const noexcept;
  std::size_t evaluated_vectors() const noexcept;  ///< whose every slot is final (terms run, or all proven colliding)
  std::size_t screened_vectors() const noexcept;   ///< whose screen ran (the evaluated ones included)
  std::size_t vectors() const noexcept;      ///< of the batch (slot_size() / vector_slots())
  std::size_t vector_slots() const noexcept; ///< slots per vector: the backend's lane width (1 before begin())

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What the obstacle stage does on a batch, counted: evaluate_obstacle_costs on one thread with work counters (its
/// results are the same as without them). `stage.obstacle` is null; `obstacle[o]` holds obstacle o's counts.
struct ObstacleStageProfile {
  std::size_t lane_width = 1;  ///< lanes per vector of the backend that ran
  ObstacleStageCounters stage;
  std::vector<ProbabilityCounters> obstacle;
};
ObstacleStageProfile profile_obstacle_stage(soa::TrajectoryBatch& batch, const ReferencePathView& path,
                                            const EvaluationSettings& settings, const ObstacleSteps& obstacles,
                                            const ObstacleCostSettings& cost_settings, Backend backend,
                                            const CollisionScreenDisks* screen = nullptr,
                                            std::vector<ScreenVerdict>* verdict = nullptr);

/// Screens every trajectory of an evaluated batch against the disks, without storing per-point states: the ego
/// box holds three inner disks (radius half_width, along its heading) and lies in three outer disks (radius
/// hypot(half_length / 3, half_width)); an inner disk meeting an obstacle's inner disk at a step is a certain
/// collision, no outer disk's sweep meeting an obstacle's outer disk in any interval is certainly none. Vectors of
/// lanes that are all infeasible get `unknown`. `verdict` is resized to the slots. The heading is the kernel's
/// (theta_r + atan2(d_s, 1 - kappa_r d)).
void screen_collisions(soa::TrajectoryBatch& batch, const ReferencePathView& path,
                       const EvaluationSettings& settings, const CollisionScreenDisks& disks, double half_length,
                       double half_width, Backend backend, std::vector<ScreenVerdict>& verdict,
                       const Executor* executor = nullptr);

}  // namespace fastfrenet::kernels
