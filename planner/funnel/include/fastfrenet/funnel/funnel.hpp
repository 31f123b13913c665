#pragma once
/// \file
/// The evaluation funnel after the batch kernels (paper, "Evaluation"): the ordered candidates go lazily, in cost
/// order, through the continuous collision check and the road-boundary check; the first that passes both is the
/// optimal trajectory (with `max_risk` set, also within that risk: the paper's risk validity check). When none
/// passes: the minimum-risk emergency trajectory (risk = max over time of collision
/// probability x harm, module M5) where predictions exist, else the emergency stopping trajectory; optionally the
/// least-infeasible trajectory when no candidate is kinematically feasible. Statistics say what was rejected why.

#include <cstdint>
#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include "fastfrenet/funnel/collision.hpp"
#include "fastfrenet/funnel/prediction.hpp"
#include "fastfrenet/funnel/road_boundary.hpp"
#include "fastfrenet/kernels/evaluate.hpp"
#include "fastfrenet/kernels/obstacles.hpp"
#include "fastfrenet/kernels/ordering.hpp"
#include "fastfrenet/soa/point_states.hpp"

namespace fastfrenet::planner {

/// Harm of a collision: the change of velocity of a perfectly inelastic collision, dv_ego = m_o / (m_e + m_o) |v_e -
/// v_o| (and m_e / (m_e + m_o) |v_e - v_o| for the other party), mapped to an injury probability by a logistic
/// model P = 1 / (1 + exp(-(b0 + b1 dv + b_side |sin phi|))) with phi the impact angle between the ego's heading and
/// the relative velocity, as in Geisslinger et al.'s ethical trajectory planning; vulnerable road users have their
/// own coefficients. Harm = P(ego occupants) + P(other party). The default coefficients are indicative (50 % at
/// ~19 m/s frontal for car occupants, ~8 m/s for pedestrians and cyclists): calibrate them to injury data.
struct HarmModel {
  double b0 = -6.0, b1 = 0.32, b_side = 1.0;                 ///< protected occupants (dv in m/s)
  double vulnerable_b0 = -3.5, vulnerable_b1 = 0.45;         ///< pedestrians, cyclists, motorcyclists
  double ego_mass = 1093.3;                                  ///< kg (CommonRoad vehicle type 2)
  /// Harm of the ego (velocity ve, heading he) hitting an obstacle of mass m with velocity vo.
  double harm(Point2 ve, double heading, Point2 vo, double mass, bool vulnerable) const;
};

/// The body headings of a kinematic single-track vehicle whose centre (b ahead of its rear axle) is tracked along a
/// planned path (course: heading of the centre's motion; curvature) as the closed loop tracks it: in each step the
/// steering moves to the angle whose circle has the next point's curvature. The body turns at v kappa_c(delta),
/// which over the step is the plan's own course change, so the body keeps the sideslip it had at the step's start:
/// body_0 = course_0 - asin(b kappa_0) and body_i = course_i - asin(b kappa_{i-1}). The pointwise
/// course_i - asin(b kappa_i) assumes the sideslip follows the curvature at once; at walking pace in a turn's exit
/// it was 0.024 rad off at the step that left the road (DEU_Muc-28_1, docs/evaluation.md). Writes body (same length
/// as course); throws InvalidInput for columns of different lengths.
void single_track_body_headings(std::span<const double> course, std::span<const double> kappa, double b,
                                std::span<double> body);

enum class FunnelOutcome : std::uint8_t {
  optimal,             ///< the cheapest candidate that is feasible, collision-free and on the road
  emergency_risk,      ///< nothing passed: the feasible candidate of least risk
  emergency_stopping,  ///< nothing passed and no predictions: the hardest feasible braking at the current offset
  least_infeasible,    ///< nothing feasible (option): the candidate whose first violation comes last
  no_solution,         ///< nothing feasible and the least-infeasible fallback is off
};
std::string_view outcome_name(FunnelOutcome o) noexcept;

struct FunnelSettings {
  double ego_half_length = 0.5 * 4.508, ego_half_width = 0.5 * 1.610;  ///< m, centred on the planned (x, y)
  /// m: the planned point's distance ahead of the rear axle of a kinematic single-track vehicle (its b), or 0.
  /// The planned heading is the course of that point; the body turns less, by the sideslip asin(b kappa), and the
  /// exact checks place the box with the body's heading (as CommonRoad judges it; single_track_body_headings). The collision screen's disks
  /// and capsules (at the steps and over the intervals) follow the planned heading, so with an offset its "clear"
  /// verdicts are not trusted (the exact check runs); its hits stay (conservative: a candidate it rejects may have
  /// passed with the body's heading, never the other way).
  double rear_axle_offset = 0.0;
  /// m added around the ego's box in the road check from the trajectory's second point on (the first is the
  /// state the vehicle is in): a tracking controller that follows the plan within millimetres then stays on the
  /// road where the plan runs along its edge.
  double road_margin = 0.0;
  /// m added to the ego box's half length in the exact collision check from the trajectory's second point on: a plan
  /// that stops right at a standing obstacle's bumper is not taken, so the replanning with its continuous
  /// acceleration (which brakes later than the plan) and the tracking keep the stop short of it.
  double collision_margin = 0.0;
  std::size_t chunk = 16;               ///< candidates whose states one kernel call computes
  /// run_funnel_best_first: entries of the order the search sorts first, more as it reads on (0: an eighth of the
  /// batch, at least 4096; the choice is the same for any value).
  std::size_t order_prefix = 0;
  std::size_t max_risk_candidates = 0;  ///< feasible candidates the risk search looks at, in cost order (0 = all)
  bool least_infeasible_fallback = false;
  /// Stop after the lazy checks: when no candidate passes, the outcome is no_solution, without the emergency choice
  /// (nor, in the best-first search, the rest of the obstacle stage and the full ordering it needs). For a caller
  /// that keeps only an optimal trajectory from this batch (the closed loop's finer level, when the coarse one already
  /// has an emergency trajectory, and its continuation and braking batches).
  bool optimal_only = false;
  /// Walk every candidate of the order, feasible or not (the collision, road and risk checks only): a caller's
  /// fallback where no feasible candidate is safe (the closed loop's PlannerConfig::safe_infeasible_fallback).
  bool ignore_kinematics = false;
  /// Risk validity check (module M5): with predictions, a candidate whose risk (max over time of collision
  /// probability x harm) exceeds this is rejected like a collision (+inf: off).
  double max_risk = std::numeric_limits<double>::infinity();
  HarmModel harm;
};

struct FunnelStatistics {
  std::size_t feasible = 0;            ///< kinematically feasible candidates
  std::size_t checked = 0;             ///< candidates that went through the collision check
  /// Rejected by the collision check (the screen's proven hits included) or by the road check. A candidate that
  /// fails both counts for the one that ran first: the walk runs first the check that rejected the last candidate.
  std::size_t rejected_collision = 0;
  std::size_t rejected_road = 0;
  std::size_t rejected_risk = 0;       ///< over max_risk
  std::size_t screened_hits = 0;       ///< collisions decided by the screen alone (no states, no exact check)
  std::size_t screened_clear = 0;      ///< candidates the screen cleared of collisions (exact check skipped)
  double screen_ms = 0, states_ms = 0, collision_ms = 0, road_ms = 0, emergency_ms = 0, total_ms = 0;
  // run_funnel_best_first only (included in total_ms):
  double obstacles_ms = 0, order_ms = 0;  ///< in the obstacle stage and the ordering
  std::size_t vectors_evaluated = 0, vectors = 0;  ///< vectors (ObstacleStage::vector_slots()) whose every slot is final, of all
  std::size_t vectors_screened = 0;  ///< vectors whose collision screen ran (those whose terms ran included)
  std::size_t rounds = 0;                        ///< obstacle-stage passes
  /// Entries at the start of the returned order that are in order (the search sorts only the part it reads; the
  /// rest of the order holds the other slots in no particular order). run_funnel: 0 (the caller's order).
  std::size_t ordered = 0;
};

struct FunnelResult {
  FunnelOutcome outcome = FunnelOutcome::no_solution;
  std::uint32_t slot = soa::TrajectoryBatch::kPaddingSlot;  ///< the chosen trajectory's slot
  double risk = 0.0;                ///< the chosen trajectory's risk (0 without predictions)
  soa::PointStates states;          ///< row 0: the chosen trajectory's per-point states (empty without one)
  FunnelStatistics stats;
};

/// What the funnel checks against: any of them may be absent (null), which skips that check or, for the
/// predictions, the risk search.
struct FunnelWorld {
  const CollisionChecker* collisions = nullptr;
  const RoadBoundary* road = nullptr;
  const kernels::ObstacleSteps* predictions = nullptr;          ///< prepared, on the planner's time grid
  const std::vector<PredictedObstacle>* obstacles = nullptr;   ///< the same obstacles: mass, vulnerability
  /// Collision-screen verdicts from evaluate_obstacle_costs (with the checker's disks); without them the funnel
  /// runs the screen itself.
  const std::vector<kernels::ScreenVerdict>* verdicts = nullptr;
};

/// Runs the funnel over `order` (order_trajectories of the evaluated batch, obstacle terms included). First the
/// collision screen (kernels::screen_collisions with the checker's disks) runs over all feasible trajectories: it
/// settles most candidates' collisions without per-point states. The others get their states from
/// kernels::evaluate_states, `chunk` candidates per call, and the exact checks, in cost order. Throws InvalidInput for an order that names slots outside the batch, or
/// predictions whose step count differs from the time grid.
FunnelResult run_funnel(soa::TrajectoryBatch& batch, std::span<const std::uint32_t> order,
                        const kernels::ReferencePathView& path, const kernels::EvaluationSettings& settings,
                        kernels::Backend backend, const FunnelWorld& world, const FunnelSettings& options = {});

/// The obstacle stage, the ordering and the funnel of a batch after evaluate(), best first: only as far as the
/// choice needs. The kernel's total cost is a lower bound of each candidate's (the obstacle terms are >= 0), so
/// candidates are taken in the order of that bound, their blocks of slots go through the obstacle stage (`stage`, begun on
/// this batch: kernels::ObstacleStage) in growing rounds, and a candidate with its exact cost enters the funnel's
/// lazy checks once that cost is below the bound of every candidate whose group has not run. The funnel therefore
/// checks the same candidates in the same order as evaluate_obstacle_costs + order_trajectories + run_funnel and
/// makes the same choice (up to exact ties of total cost), having computed the obstacle terms of the cheap part of
/// the batch only: in a cycle that finds an optimal trajectory, the slots of blocks that did not run keep the
/// kernel's total_cost and obstacle terms 0, and `order` holds every slot, the first stats.ordered of them in the
/// kernel-cost order (the search sorts only the part it reads: kernels::order_first). When no candidate passes,
/// every block runs and `order` is order_trajectories' (the emergency choice sees every exact cost). Throws
/// InvalidInput as run_funnel; `stage` must have been begun on this batch after evaluate().
FunnelResult run_funnel_best_first(soa::TrajectoryBatch& batch, kernels::ObstacleStage& stage,
                                   std::vector<std::uint32_t>& order, const kernels::ReferencePathView& path,
                                   const kernels::EvaluationSettings& settings, kernels::Backend backend,
                                   const FunnelWorld& world, const FunnelSettings& options = {},
                                   const kernels::Executor* executor = nullptr,
                                   kernels::OrderingWorkspace* ordering = nullptr);

}  // namespace fastfrenet::planner
