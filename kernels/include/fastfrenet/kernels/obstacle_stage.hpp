#pragma once
/// \file
/// The obstacle stage over groups of a TrajectoryBatch (lane-generic): rebuilds each trajectory's Cartesian pose per
/// point with the fused kernel's own walk (visit_points) and transform, and integrates the obstacle terms of
/// obstacle_terms.hpp against every present obstacle. Per-point poses are never stored.

#include <algorithm>
#include <cmath>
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

/// The collision screen for one vector of lanes (obstacles.hpp, screen_collisions), from the same walk over the
/// points as every other stage. The ego box (half sizes hl >= hw) holds three inner disks of radius hw at offsets
/// 0, +-(hl - hw) along its heading, and lies in three outer disks of radius hypot(hl / 3, hw) at 0, +-2 hl / 3.
template <class L>
inline void screen_lanes(const BatchPointers& b, const GroupShape& shape, const GroupTable<lane_value_t<L>>& tab,
                         const EvaluationSettings& st, const ScreenPointers& sp, std::size_t base, std::size_t lateral) {
  using T = lane_value_t<L>;
  constexpr std::size_t W = lane_width<L>;
  const std::size_t n = st.grid.points;
  const L zero = broadcast<L>(T(0)), one = broadcast<L>(T(1)), half = broadcast<L>(T(0.5));
  const L c3 = load_from_double<L>(b.lat[0] + lateral);
  const L c4 = load_from_double<L>(b.lat[1] + lateral);
  const L c5 = load_from_double<L>(b.lat[2] + lateral);
  const L end_d = load_from_double<L>(b.lat_d1 + lateral);
  const L inner_r = broadcast<L>(static_cast<T>(sp.half_width));
  const L inner_off = broadcast<L>(static_cast<T>(std::max(0.0, sp.half_length - sp.half_width)));
  const L outer_r = broadcast<L>(static_cast<T>(std::hypot(sp.half_length / 3.0, sp.half_width)));
  const L outer_off = broadcast<L>(static_cast<T>(2.0 * sp.half_length / 3.0));
  const L box_r = broadcast<L>(static_cast<T>(std::hypot(sp.half_length, sp.half_width)));
  L hit = zero, near = zero;
  L px = zero, py = zero, pc = zero, ps = zero;  // previous point's position and heading
  bool all_hit = false;
  auto point = [&](std::size_t i, L d, L du, L, bool parallel) FASTFRENET_INLINE {
    if (all_hit) return;  // every lane collides: nothing left to learn
    const L d_s = parallel ? zero : (shape.arc_mode ? du : du * broadcast<L>(tab.inv_s_dot[i]));
    const L one_krd = fmadd(-broadcast<L>(tab.kappa_r[i]), d, one);
    const L inv_h = rsqrt_full(fmadd(one_krd, one_krd, d_s * d_s));
    const L cos_dt = one_krd * inv_h, sin_dt = d_s * inv_h;
    const L cos_r = broadcast<L>(static_cast<T>(tab.cos_r[i])), sin_r = broadcast<L>(static_cast<T>(tab.sin_r[i]));
    const L x = fmadd(-d, sin_r, broadcast<L>(static_cast<T>(tab.x_r[i])));
    const L y = fmadd(d, cos_r, broadcast<L>(static_cast<T>(tab.y_r[i])));
    const L c = fmadd(cos_r, cos_dt, -sin_r * sin_dt), s = fmadd(sin_r, cos_dt, cos_r * sin_dt);
    // Lanes already hit or near need no outer test (they cannot be clear any more).
    const bool outer_needed = !all_lanes<L>((hit > zero) || (near > zero));
    // Definite overlap at step i: an inner disk of the ego meets an inner disk of an obstacle.
    for (std::uint32_t k = sp.inner_begin[i]; k < sp.inner_begin[i + 1]; ++k) {
      const L ox = broadcast<L>(static_cast<T>(sp.inner_x[k])) - x, oy = broadcast<L>(static_cast<T>(sp.inner_y[k])) - y;
      const L r = inner_r + broadcast<L>(static_cast<T>(sp.inner_r[k]));
      const L along = fmadd(c, ox, s * oy), across = fmadd(c, oy, -s * ox);
      // Nearest of the three ego disk centres (offsets -o, 0, +o along the heading) to the obstacle disk.
      const L u = abs(along) - min(abs(along), inner_off);
      hit = select(fmadd(u, u, across * across) <= r * r, one, hit);
    }
    // Interval [i - 1, i] (or step 0 alone with one step). Each outer disk sweeps a segment, which lies in the disk
    // around the segment's midpoint with half its length added; half the longest of the three segments is at most
    // half = (|p_i - p_{i-1}| + o |h_i - h_{i-1}|) / 2 (h: the unit heading, o: the offset). First the whole box's
    // sweep against each obstacle disk, then, for the lanes that come near, the three disks.
    all_hit = all_lanes<L>(hit > zero);
    if (outer_needed && (i > 0 || sp.intervals == sp.steps)) {
      const std::size_t iv = i > 0 ? i - 1 : 0;
      const bool first = i == 0;
      const L bx = first ? x : px, by = first ? y : py, bc = first ? c : pc, bs = first ? s : ps;
      const L half_move = half * fmadd(outer_off, sqrt_lanes(fmadd(c - bc, c - bc, (s - bs) * (s - bs))),
                                       sqrt_lanes(fmadd(x - bx, x - bx, (y - by) * (y - by))));
      const L mx = (x + bx) * half, my = (y + by) * half, mc = (c + bc) * half, ms = (s + bs) * half;
      for (std::uint32_t k = sp.outer_begin[iv]; k < sp.outer_begin[iv + 1]; ++k) {
        const L ox = broadcast<L>(static_cast<T>(sp.outer_x[k])) - mx;
        const L oy = broadcast<L>(static_cast<T>(sp.outer_y[k])) - my;
        const L rk = broadcast<L>(static_cast<T>(sp.outer_r[k])) + half_move;
        const L whole = rk + box_r;
        const auto coarse = fmadd(ox, ox, oy * oy) <= whole * whole;
        if (!any_lane<L>(coarse)) continue;
        // The three disks' midpoints are the midpoint's disks along the mean heading (mc, ms) to within
        // o |h_i - h_{i-1}| / 2, which half_move already holds.
        const L along = fmadd(mc, ox, ms * oy), across = fmadd(mc, oy, -ms * ox);
        const L u = abs(along) - min(abs(along), outer_off);
        const L r = rk + outer_r;
        near = select(coarse && (fmadd(u, u, across * across) <= r * r), one, near);
      }
    }
    px = x, py = y, pc = c, ps = s;
  };
  visit_points<L>(b, shape, *tab.lateral, n, lateral, c3, c4, c5, end_d, point);
  alignas(64) T h[W], nr[W];
  store(hit, h), store(near, nr);
  for (std::size_t j = 0; j < W; ++j)
    sp.verdict[base + j] = h[j] > T(0) ? 1 : (nr[j] > T(0) ? 2 : 0);
}

/// The collision screen for groups [g0, g1).
template <class L>
inline void screen_groups(const BatchPointers& b, const ReferencePathView& path, const EvaluationSettings& st,
                          const ScreenPointers& sp, std::size_t g0, std::size_t g1) {
  using T = lane_value_t<L>;
  constexpr std::size_t W = lane_width<L>;
  LateralBasis<T> time_basis;
  fill_time_basis(b, st, time_basis);
  GroupTable<T> tab;
  for (std::size_t g = g0; g < g1; ++g) {
    const std::size_t begin = b.group_slot_begin[g];
    const std::size_t end = begin + b.group_count[g];
    bool table_filled = false;
    GroupShape shape{};
    for (std::size_t base = begin; base < end; base += W) {
      bool any_feasible = false;
      for (std::size_t j = 0; j < W && !any_feasible; ++j) any_feasible = b.feasible[base + j] != 0;
      if (!any_feasible) {
        for (std::size_t j = 0; j < W; ++j) sp.verdict[base + j] = 2;
        continue;
      }
      if (!table_filled) {
        shape = fill_group_table(b, g, path, st, true, time_basis, tab);
        table_filled = true;
      }
      screen_lanes<L>(b, shape, tab, st, sp, base, b.group_lateral_begin[g] + base - begin);
    }
  }
}

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET
