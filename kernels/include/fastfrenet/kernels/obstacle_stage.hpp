#pragma once
/// \file
/// The obstacle stage over groups of a TrajectoryBatch (lane-generic): rebuilds each trajectory's Cartesian pose per
/// point with the fused kernel's own walk (visit_points) and transform, and integrates the obstacle terms of
/// obstacle_terms.hpp against every present obstacle. Per-point poses are never stored.

#include <cstdint>
#include <vector>

#include "fastfrenet/kernels/batch_pointers.hpp"
#include "fastfrenet/kernels/obstacle_terms.hpp"
#include "fastfrenet/kernels/pipeline.hpp"

namespace fastfrenet::kernels::FASTFRENET_TARGET {

template <class L>
inline void obstacle_lanes(const BatchPointers& b, const GroupShape& shape, const GroupTable<lane_value_t<L>>& tab,
                           const EvaluationSettings& st, const ObstaclePointers& ob,
                           const ObstaclePoint<lane_value_t<L>>* points, std::size_t base, std::size_t lateral) {
  using T = lane_value_t<L>;
  constexpr std::size_t W = lane_width<L>;
  const std::size_t n = st.grid.points;
  const double dt = st.grid.dt;
  const L zero = broadcast<L>(T(0)), one = broadcast<L>(T(1));
  const L c3 = load_from_double<L>(b.lat[0] + lateral);
  const L c4 = load_from_double<L>(b.lat[1] + lateral);
  const L c5 = load_from_double<L>(b.lat[2] + lateral);
  const L end_d = load_from_double<L>(b.lat_d1 + lateral);
  const L hl = broadcast<L>(static_cast<T>(ob.half_length)), hw = broadcast<L>(static_cast<T>(ob.half_width));
  const L min_dist = broadcast<L>(static_cast<T>(ob.min_distance));
  const L min_maha = broadcast<L>(static_cast<T>(ob.min_mahalanobis));
  L prob = zero, dist = zero, maha = zero;
  const double horizon = st.grid.horizon();

  auto point = [&](std::size_t i, L d, L du, L /*duu*/, bool parallel) FASTFRENET_INLINE {
    // Pose: p = p_r + d n_r; heading = theta_r + atan2(d_s, 1 - kappa_r d) as its cosine and sine.
    const L d_s = parallel ? zero : (shape.arc_mode ? du : du * broadcast<L>(tab.inv_s_dot[i]));
    const L one_krd = fmadd(-broadcast<L>(tab.kappa_r[i]), d, one);
    const L inv_h = rsqrt_full(fmadd(one_krd, one_krd, d_s * d_s));
    const L cos_dt = one_krd * inv_h, sin_dt = d_s * inv_h;
    const L cos_r = broadcast<L>(static_cast<T>(tab.cos_r[i])), sin_r = broadcast<L>(static_cast<T>(tab.sin_r[i]));
    const L x = fmadd(-d, sin_r, broadcast<L>(static_cast<T>(tab.x_r[i])));
    const L y = fmadd(d, cos_r, broadcast<L>(static_cast<T>(tab.y_r[i])));
    const L c = fmadd(cos_r, cos_dt, -sin_r * sin_dt);
    const L s = fmadd(sin_r, cos_dt, cos_r * sin_dt);
    // Trapezoid weight of point i; the Mahalanobis term also fades linearly to 0 at the horizon.
    const double w = (i == 0 || i + 1 == n) ? 0.5 * dt : dt;
    const double fade = 1.0 - static_cast<double>(i) * dt / horizon;
    for (std::size_t o = 0; o < ob.obstacles; ++o) {
      const std::size_t k = o * ob.steps + i;
      if (!ob.present[k]) continue;
      const ObstaclePoint<T>& op = points[k];
      const L wl = broadcast<L>(static_cast<T>(w));
      prob = fmadd(wl, collision_probability(x, y, c, s, hl, hw, op), prob);
      dist = fmadd(wl, inverse_squared_distance(x, y, op, min_dist), dist);
      maha = fmadd(broadcast<L>(static_cast<T>(w * fade)), inverse_mahalanobis(x, y, op, min_maha), maha);
    }
  };
  visit_points<L>(b, shape, *tab.lateral, n, lateral, c3, c4, c5, end_d, point);

  const L terms[3] = {prob, dist, maha};
  L added = zero;
  alignas(64) T tmp[W];
  for (std::size_t t = 0; t < 3; ++t) {
    added = fmadd(broadcast<L>(static_cast<T>(ob.weights[t])), terms[t], added);
    store(terms[t], tmp);
    float* out = b.cost[soa::kNumKernelCostTerms + t] + base;
    for (std::size_t j = 0; j < W; ++j) out[j] = static_cast<float>(tmp[j]);
  }
  store(added, tmp);
  for (std::size_t j = 0; j < W; ++j) b.total_cost[base + j] += static_cast<double>(tmp[j]);
}

/// The obstacle stage for groups [g0, g1) with lane type L (tables on the stack, as evaluate_groups).
template <class L>
inline void obstacle_groups(const BatchPointers& b, const ReferencePathView& path, const EvaluationSettings& st,
                            const ObstaclePointers& ob, std::size_t g0, std::size_t g1) {
  using T = lane_value_t<L>;
  constexpr std::size_t W = lane_width<L>;
  LateralBasis<T> time_basis;
  fill_time_basis(b, st, time_basis);
  GroupTable<T> tab;
  // The obstacles' per-step values in the lane precision, once per call (shared by every trajectory).
  std::vector<ObstaclePoint<T>> points(ob.obstacles * ob.steps);
  for (std::size_t k = 0; k < points.size(); ++k)
    points[k] = {static_cast<T>(ob.x[k]),      static_cast<T>(ob.y[k]),      static_cast<T>(ob.cov_xx[k]),
                 static_cast<T>(ob.cov_xy[k]), static_cast<T>(ob.cov_yy[k]), static_cast<T>(ob.inv_xx[k]),
                 static_cast<T>(ob.inv_xy[k]), static_cast<T>(ob.inv_yy[k]), static_cast<T>(ob.reach[k])};
  for (std::size_t g = g0; g < g1; ++g) {
    const std::size_t begin = b.group_slot_begin[g];
    const std::size_t end = begin + b.group_count[g];
    bool table_filled = false;
    GroupShape shape{};
    for (std::size_t base = begin; base < end; base += W) {
      bool any_feasible = !ob.skip_infeasible;
      for (std::size_t j = 0; j < W && !any_feasible; ++j) any_feasible = b.feasible[base + j] != 0;
      if (!any_feasible) {  // all infeasible: the terms stay 0 (the batch may be reused: write them)
        for (std::size_t t = 0; t < 3; ++t)
          for (std::size_t j = 0; j < W; ++j) b.cost[soa::kNumKernelCostTerms + t][base + j] = 0.0f;
        continue;
      }
      if (!table_filled) {
        shape = fill_group_table(b, g, path, st, true, time_basis, tab);
        table_filled = true;
      }
      obstacle_lanes<L>(b, shape, tab, st, ob, points.data(), base, b.group_lateral_begin[g] + base - begin);
    }
  }
}

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET
