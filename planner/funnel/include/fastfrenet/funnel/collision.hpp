#pragma once
/// \file
/// Continuous collision checking of ego trajectories against obstacles over the steps of one planning cycle:
/// every obstacle's occupancy is swept over each pair of consecutive steps, the ego's box likewise, and two sweeps
/// of the same interval collide when they share a point (the paper's "OBB over two consecutive states", here the
/// exact convex hull of the two boxes). A bounding-circle broadphase over structure-of-arrays runs before the exact
/// separating-axis narrow phase (geometry.hpp).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "fastfrenet/frame/geometry.hpp"
#include "fastfrenet/funnel/prediction.hpp"
#include "fastfrenet/kernels/obstacles.hpp"
#include "fastfrenet/scenario/scenario.hpp"

namespace fastfrenet::planner {

/// An ego trajectory as the checks see it: centre positions and headings at the points of the time grid.
struct PoseSequence {
  std::span<const double> x, y, heading;
  double half_length = 0.0, half_width = 0.0;
  std::size_t size() const noexcept { return x.size(); }
};

/// Throws InvalidInput for columns of different lengths, non-finite poses or half sizes that are not > 0.
void validate_poses(const PoseSequence& poses);
/// The ego's box at every point of a pose sequence (oriented_box of each pose; validated first).
std::vector<RoundedConvex> ego_boxes(const PoseSequence& poses);

/// The scenario's obstacles as the collision checker stages them, per obstacle and absolute time step: the convex
/// pieces, the disks inside them, and the pieces of the interval [t, t + 1] (sweeps, or both ends). Consecutive
/// planning cycles share all but one step, so a closed loop that keeps one cache per scenario (from_scenario with
/// it) computes each step's hulls once instead of once per cycle; the checker it builds is the same.
class OccupancyCache {
 public:
  struct Disk {
    Point2 centre;
    double radius;
    std::uint32_t piece = 0;  ///< the index of the piece (in Step::pieces) that holds it
  };
  struct Step {
    bool ready = false, swept_ready = false;
    std::vector<RoundedConvex> pieces;  ///< at the step (empty: absent)
    std::vector<Disk> inner;            ///< a disk inside each piece
    std::vector<RoundedConvex> swept;   ///< staged for [t, t + 1]
  };
  /// For `scenario`, which must outlive the cache.
  explicit OccupancyCache(const Scenario& scenario);
  /// Obstacle `index` (in scenario.obstacles) at step t; with_sweep: also its pieces for [t, t + 1].
  const Step& at(std::size_t index, int t, bool with_sweep);

 private:
  const Scenario* scenario_;
  struct PerObstacle {
    int base = 0;
    std::vector<Step> steps;  ///< steps[t - base]
  };
  std::vector<PerObstacle> obstacles_;
  Step& slot(std::size_t index, int t);
};

class CollisionChecker {
 public:
  /// An empty checker over `steps` time steps (>= 1).
  explicit CollisionChecker(std::size_t steps);

  /// The scenario's obstacles as they really are at time steps first_step .. first_step + steps - 1
  /// (Obstacle::occupancy_at: trajectories, occupancy sets, static shapes; polygons triangulated). Obstacles that
  /// do not exist at a step are absent there. `skip` names obstacles to leave out (e.g. the ego itself).
  static CollisionChecker from_scenario(const Scenario& scenario, int first_step, std::size_t steps,
                                        std::span<const ElementId> skip = {});
  /// The same through `cache` (built for the same scenario): identical result, each step's pieces computed once.
  static CollisionChecker from_scenario(const Scenario& scenario, int first_step, std::size_t steps,
                                        std::span<const ElementId> skip, OccupancyCache& cache);
  /// from_scenario through `cache` into this checker (its steps()), which keeps its memory: a closed loop that
  /// reuses one checker allocates nothing per cycle once warm. Finalized.
  void assign_from_scenario(const Scenario& scenario, int first_step, std::span<const ElementId> skip,
                            OccupancyCache& cache);
  /// Removes every obstacle (the memory stays).
  void clear();

  /// The predicted obstacles as boxes (length x width) at their predicted positions and orientations; steps
  /// without a prediction are absent. Every prediction must have `steps` entries.
  static CollisionChecker from_predictions(const std::vector<PredictedObstacle>& obstacles, std::size_t steps);

  /// Adds an obstacle given per step as convex pieces (an empty step: absent). `per_step.size()` must equal steps().
  /// Call finalize() after the last one.
  void add_obstacle(ElementId id, const std::vector<std::vector<RoundedConvex>>& per_step);
  /// Adds a predicted obstacle as its box (length x width) at its first steps() predicted poses (it needs at least
  /// that many; steps without a prediction are absent). Call finalize() after the last one.
  void add_prediction(const PredictedObstacle& obstacle);
  /// Lays the swept pieces out for queries (from_scenario calls it).
  void finalize();

  struct Hit {
    std::size_t interval;  ///< collision within [t_i, t_{i+1}] (or at step 0 when the checker has one step)
    ElementId obstacle;
  };
  /// The first interval in which the ego's sweep meets an obstacle's sweep, or nullopt. The pose sequence must
  /// have steps() points and finite values; the checker must be finalized (else InvalidInput). Thread-safe.
  /// Intervals before `first_interval` are not checked (a margin check that leaves out the sweep from the state
  /// the vehicle is in).
  std::optional<Hit> first_collision(const PoseSequence& ego, std::size_t first_interval = 0) const;
  /// first_collision(ego, first_interval).has_value(), for a search over many candidates that only needs the
  /// verdict: the interval `*hint` first (where the last candidate collided: neighbours in cost order collide
  /// alike, often late in the horizon), then the others in order; a collision found sets `*hint`.
  bool collides(const PoseSequence& ego, std::size_t first_interval, std::size_t* hint) const;

  /// Disks for kernels::screen_collisions: per interval the swept pieces' bounding circles, per step a disk inside
  /// each piece (centroid and its distance to the nearest edge, plus the piece's radius; three along a box), each
  /// with its obstacle's index (in the order added), and where an obstacle's pieces at two steps are swept piece by
  /// piece, each disk's counterpart at the step before (inner_prev). Needs finalize().
  const kernels::CollisionScreenDisks& screen_disks() const;

  std::size_t steps() const noexcept { return steps_; }
  std::size_t intervals() const noexcept { return intervals_; }
  std::size_t obstacle_count() const noexcept { return ids_.size(); }
  /// Swept pieces stored (for statistics).
  std::size_t piece_count() const noexcept { return pieces_.size(); }

 private:
  /// first_collision's and collides' checks of the checker and the poses (InvalidInput).
  void validate_query(const PoseSequence& ego) const;
  /// Interval i's test of first_collision (`near`: scratch).
  std::optional<Hit> interval_hit(const PoseSequence& ego, std::size_t i, std::vector<std::uint8_t>& near) const;

  std::size_t steps_, intervals_;
  std::vector<ElementId> ids_;
  // Staged per interval by add_obstacle, then laid out contiguously by finalize().
  std::vector<std::vector<std::pair<std::uint32_t, RoundedConvex>>> staged_;
  bool finalized_ = false;
  std::vector<std::uint32_t> begin_;  ///< pieces of interval i: [begin_[i], begin_[i + 1])
  std::vector<RoundedConvex> pieces_;
  std::vector<double> cx_, cy_, r_;   ///< bounding circles, structure-of-arrays for the broadphase loop
  std::vector<std::uint32_t> owner_;
  struct Disk {
    Point2 centre;
    double radius;
    std::uint32_t owner = 0;
    std::uint32_t piece = 0;  ///< the index of its piece among its owner's pieces at the step
  };
  std::vector<std::vector<Disk>> inner_staged_;  ///< per step, disks inside each piece
  static void append_inner_disks(const RoundedConvex& piece, std::vector<Disk>& out);
  /// The disks of every piece of a step, each tagged with its piece's index.
  static void append_inner_disks(const std::vector<RoundedConvex>& pieces, std::vector<Disk>& out);
  void link_inner_disks();  ///< disks_.inner_prev from inner_staged_ (finalize)
  friend class OccupancyCache;
  /// The pieces add_obstacle stages for an interval from the pieces at its two ends, each passed to out(piece).
  template <class Out>
  static void stage_interval(const std::vector<RoundedConvex>& a, const std::vector<RoundedConvex>& b, const Out& out);
  kernels::CollisionScreenDisks disks_;
};

}  // namespace fastfrenet::planner
