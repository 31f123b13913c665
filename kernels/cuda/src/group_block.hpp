#pragma once
// The work of one CUDA block (one group of the batch) as plain host-device functions, so the same steps run on the
// device (evaluator.cu: one thread per point, then one thread per trajectory, with barriers in between) and in the
// host emulation test (tests/kernels/cuda_block_emulation_test.cpp), which checks the decomposition against the
// CPU backend on machines without a GPU. The math itself is pipeline.hpp's.

#ifndef FASTFRENET_TARGET
#define FASTFRENET_TARGET cuda_device
#endif
#include "fastfrenet/kernels/obstacle_stage.hpp"
#include "fastfrenet/kernels/pipeline.hpp"

#include <limits>

namespace fastfrenet::kernels::FASTFRENET_TARGET {

/// Per-block shared memory: the group's table and the time basis (float lanes: about 44 KB at kMaxPoints).
struct BlockTables {
  LateralBasis<float> time_basis;
  GroupTable<float> tab;
  GroupShape shape;
  unsigned path_bad;
};

/// Everything the kernels read that is not a batch column, in device memory (so a captured graph replays with the
/// values of the current cycle).
struct DeviceParams {
  BatchPointers b;
  ReferencePathView path;
  EvaluationSettings settings;
  std::uint32_t slots;
  /// The obstacle stage in the same pass (obstacles > 0 or any term requested): its scalars and `present`; the
  /// per-step values in float (`points`, obstacle-major as ObstacleSteps).
  bool with_obstacles = false;
  ObstaclePointers ob{};
  const ObstaclePoint<float>* points = nullptr;
  /// The collision screen in the same pass (ob.screen points here when it runs).
  ScreenPointers screen{};
};

/// Step 1, one thread: the group's shape; the table's lateral basis (time or arc length).
FASTFRENET_HD inline void block_begin(const DeviceParams& p, std::size_t g, BlockTables& t) {
  t.shape = group_shape(p.b, g, p.settings);
  t.path_bad = static_cast<unsigned>(p.settings.grid.points);
  t.tab.lateral = t.shape.arc_mode ? &t.tab.arc_basis : &t.time_basis;
}

/// Step 2, one thread per point i: the time basis and the group table at i; false when s(t_i) is off the path (the
/// block keeps the smallest such i as path_bad).
FASTFRENET_HD inline bool block_point(const DeviceParams& p, std::size_t g, std::size_t i, BlockTables& t) {
  const BatchPointers& b = p.b;
  t.time_basis.set(i, static_cast<double>(i) * p.settings.grid.dt, b.lat_initial[0], b.lat_initial[1], b.lat_initial[2]);
  return fill_group_point(b, g, p.path, p.settings, p.with_obstacles, t.shape, i, t.tab);
}

/// Step 3, one thread per trajectory j of the group: the fused kernel with float lanes, then (with obstacles) the
/// obstacle stage and the collision screen for the same trajectory, which add the terms to the total cost (+inf for
/// a certain collision; skipped for an infeasible one when skip_infeasible, as the scalar backend skips a vector of
/// one lane).
FASTFRENET_HD inline void block_lane(const DeviceParams& p, std::size_t g, std::size_t j, const BlockTables& t) {
  GroupShape shape = t.shape;
  shape.path_bad = t.path_bad;
  const std::size_t begin = p.b.group_slot_begin[g], lateral = p.b.group_lateral_begin[g];
  const std::size_t slot = begin + j;
  evaluate_lanes<float, false>(p.b, shape, t.tab, p.settings, nullptr, slot, lateral + j);
  if (!p.with_obstacles) return;
  if (p.ob.skip_infeasible && p.b.feasible[slot] == 0) {  // as obstacle_groups does for a skipped vector
    for (std::size_t k = 0; k < 3; ++k) p.b.cost[soa::kNumKernelCostTerms + k][slot] = 0.0f;
    if (p.ob.screen != nullptr) p.ob.screen->verdict[slot] = 2;
    return;
  }
  obstacle_lanes<float>(p.b, shape, t.tab, p.settings, p.ob, p.points, slot, lateral + j);
}

/// The obstacles' per-step values in float, as the CPU's obstacle stage converts them (obstacle_groups).
inline void convert_obstacle_points(const ObstaclePointers& ob, ObstaclePoint<float>* out) {
  for (std::size_t k = 0; k < ob.obstacles * ob.steps; ++k)
    out[k] = {static_cast<float>(ob.x[k]),      static_cast<float>(ob.y[k]),      static_cast<float>(ob.cov_xx[k]),
              static_cast<float>(ob.cov_xy[k]), static_cast<float>(ob.cov_yy[k]), static_cast<float>(ob.inv_xx[k]),
              static_cast<float>(ob.inv_xy[k]), static_cast<float>(ob.inv_yy[k]), static_cast<float>(ob.reach[k])};
}

/// The sort key of slot s for the device ordering: its total cost when it is a feasible trajectory, +inf for
/// infeasible and padding slots.
FASTFRENET_HD inline double order_key(const DeviceParams& p, std::uint32_t s, bool& feasible) {
  const std::uint32_t g = p.b.slot_group[s];
  const bool real = s - p.b.group_slot_begin[g] < p.b.group_count[g];
  feasible = real && p.b.feasible[s] != 0;
  return feasible ? p.b.total_cost[s] : std::numeric_limits<double>::infinity();
}

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET
