#pragma once
/// \file
/// Work counts of the obstacle stage, for profiling (profile_obstacle_stage in obstacles.hpp): plain structs that
/// the lane-generic code increments through a pointer when one is given (never on the hot path otherwise).

#include <cstdint>

namespace fastfrenet::kernels {

/// Work counts of the collision-probability term per obstacle (profile_obstacle_stage; host, one thread). A call is
/// one vector of lanes at one point against one present obstacle; it is counted once, by the costliest path any of
/// its lanes took.
struct ProbabilityCounters {
  std::uint64_t calls = 0;
  std::uint64_t culled_by_reach = 0;  ///< no lane within reach of the mean (the first, cheapest test)
  std::uint64_t culled_by_axis = 0;   ///< no lane within 5 sigma along or across the ego's axes
  std::uint64_t closed_form = 0;      ///< active lanes, none needs the quadrature
  std::uint64_t quadrature[4] = {};   ///< quadrature with 4 / 6 / 8 / 12 nodes for the vector
  std::uint64_t lanes_active = 0, lanes_closed_form = 0, lanes_quadrature = 0;
};

/// Work counts of the obstacle stage (vectors of lanes; the per-obstacle counters follow in `obstacle`).
struct ObstacleStageCounters {
  std::uint64_t groups = 0;              ///< groups whose table was filled (they hold a feasible vector)
  std::uint64_t vectors = 0;             ///< vectors of lanes of the batch
  std::uint64_t vectors_infeasible = 0;  ///< skipped: every lane infeasible
  std::uint64_t vectors_proven_colliding = 0;  ///< the screen proved every lane colliding: no terms integrated
  std::uint64_t vector_points = 0;       ///< (vector, point) pairs whose terms were integrated
  std::uint64_t screen_points = 0;       ///< (vector, point) pairs the screen looked at (pose built)
  std::uint64_t screen_inner_tests = 0;  ///< vector tests against inner disks (certain hits)
  std::uint64_t screen_outer_tests = 0;  ///< vector coarse tests against outer disks (after the prefilter)
  std::uint64_t screen_outer_skipped = 0;  ///< outer disks the scalar prefilter decided
  ProbabilityCounters* obstacle = nullptr;  ///< one per obstacle
};

}  // namespace fastfrenet::kernels
