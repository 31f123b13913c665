#pragma once
/// \file
/// The obstacle stage over groups of a TrajectoryBatch (lane-generic): rebuilds each trajectory's Cartesian pose per
/// point with the fused kernel's own walk (visit_points) and transform, integrates the obstacle terms of
/// obstacle_terms.hpp against every present obstacle and, optionally in the same pass, runs the collision screen.
/// Per-point poses are never stored.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "fastfrenet/kernels/batch_pointers.hpp"
#include "fastfrenet/kernels/obstacle_terms.hpp"
#include "fastfrenet/kernels/pipeline.hpp"

namespace fastfrenet::kernels::FASTFRENET_TARGET {

template <class L>
struct Pose {
  L x, y, c, s;  ///< centre and heading (cos, sin)
};

/// The ego pose at point i from the lateral state: p = p_r + d n_r, heading theta_r + atan2(d_s, 1 - kappa_r d).
template <class L>
FASTFRENET_HD FASTFRENET_INLINE inline Pose<L> pose_at(const GroupShape& shape, const GroupTable<lane_value_t<L>>& tab,
                                         std::size_t i, L d, L du, bool parallel) {
  using T = lane_value_t<L>;
  const L zero = broadcast<L>(T(0)), one = broadcast<L>(T(1));
  const L d_s = parallel ? zero : (shape.arc_mode ? du : du * broadcast<L>(tab.inv_s_dot[i]));
  const L one_krd = fmadd(-broadcast<L>(tab.kappa_r[i]), d, one);
  const L inv_h = rsqrt_full(fmadd(one_krd, one_krd, d_s * d_s));
  const L cos_dt = one_krd * inv_h, sin_dt = d_s * inv_h;
  const L cos_r = broadcast<L>(static_cast<T>(tab.cos_r[i])), sin_r = broadcast<L>(static_cast<T>(tab.sin_r[i]));
  return {fmadd(-d, sin_r, broadcast<L>(static_cast<T>(tab.x_r[i]))),
          fmadd(d, cos_r, broadcast<L>(static_cast<T>(tab.y_r[i]))), fmadd(cos_r, cos_dt, -sin_r * sin_dt),
          fmadd(sin_r, cos_dt, cos_r * sin_dt)};
}

/// The collision screen of one vector of lanes (obstacles.hpp, screen_collisions). The ego box (half sizes
/// hl >= hw) holds a capsule of radius hw along its heading (three disks of radius hw at 0, +-(hl - hw) and what lies
/// between them) and lies in three outer disks of radius hypot(hl / 3, hw) at 0, +-2 hl / 3.
template <class L>
struct ScreenAccumulator {
  using T = lane_value_t<L>;
  const ScreenPointers sp;  // a copy: small, and the stage may pass an empty one
  L zero = broadcast<L>(T(0)), one = broadcast<L>(T(1)), half = broadcast<L>(T(0.5));
  L inner_r = broadcast<L>(static_cast<T>(sp.half_width));
  L inner_off = broadcast<L>(static_cast<T>(sp.half_length > sp.half_width ? sp.half_length - sp.half_width : 0.0));
  L outer_r = broadcast<L>(static_cast<T>(std::sqrt(sp.half_length * sp.half_length / 9.0 + sp.half_width * sp.half_width)));
  L outer_off = broadcast<L>(static_cast<T>(2.0 * sp.half_length / 3.0));
  L box_r = broadcast<L>(static_cast<T>(std::sqrt(sp.half_length * sp.half_length + sp.half_width * sp.half_width)));
  L hit = zero, near = zero;
  Pose<L> prev{zero, zero, zero, zero};
  bool all_hit = false;  ///< every lane collides: nothing left to learn

  FASTFRENET_HD explicit ScreenAccumulator(const ScreenPointers& p) : sp(p) {}

  FASTFRENET_HD FASTFRENET_INLINE void add(std::size_t i, const Pose<L>& p) {
    // Lanes already hit or near need no outer test (they cannot be clear any more).
    const bool outer_needed = !all_lanes<L>((hit > zero) || (near > zero));
    // Certain overlap at step i: the ego's capsule meets an obstacle's inner disk.
    for (std::uint32_t k = sp.inner_begin[i]; k < sp.inner_begin[i + 1]; ++k) {
      const L ox = broadcast<L>(static_cast<T>(sp.inner_x[k])) - p.x, oy = broadcast<L>(static_cast<T>(sp.inner_y[k])) - p.y;
      const L r = inner_r + broadcast<L>(static_cast<T>(sp.inner_r[k]));
      const L along = fmadd(p.c, ox, p.s * oy), across = fmadd(p.c, oy, -p.s * ox);
      const L u = abs(along) - min(abs(along), inner_off);
      hit = select(fmadd(u, u, across * across) <= r * r, one, hit);
    }
    all_hit = all_lanes<L>(hit > zero);
    // Interval [i - 1, i] (or step 0 alone with one step). Each outer disk sweeps a segment, which lies in the disk
    // around the segment's midpoint with half its length added; half the longest of the three segments is at most
    // (|p_i - p_{i-1}| + o |h_i - h_{i-1}|) / 2 (h: the unit heading, o: the offset). The midpoints are
    // m + o_j (h_i + h_{i-1}) / 2: the segment through them, in the frame of the (shorter than unit) mean heading,
    // is tested as a capsule, which can only overstate nearness. First the whole box, then the capsule.
    if (outer_needed && (i > 0 || sp.intervals == sp.steps)) {
      const std::size_t iv = i > 0 ? i - 1 : 0;
      const Pose<L> b = i > 0 ? prev : p;
      const L half_move = half * fmadd(outer_off, sqrt_lanes(fmadd(p.c - b.c, p.c - b.c, (p.s - b.s) * (p.s - b.s))),
                                       sqrt_lanes(fmadd(p.x - b.x, p.x - b.x, (p.y - b.y) * (p.y - b.y))));
      const L mx = (p.x + b.x) * half, my = (p.y + b.y) * half, mc = (p.c + b.c) * half, ms = (p.s + b.s) * half;
      for (std::uint32_t k = sp.outer_begin[iv]; k < sp.outer_begin[iv + 1]; ++k) {
        const L ox = broadcast<L>(static_cast<T>(sp.outer_x[k])) - mx;
        const L oy = broadcast<L>(static_cast<T>(sp.outer_y[k])) - my;
        const L rk = broadcast<L>(static_cast<T>(sp.outer_r[k])) + half_move;
        const L whole = rk + box_r;
        const auto coarse = fmadd(ox, ox, oy * oy) <= whole * whole;
        if (!any_lane<L>(coarse)) continue;
        const L along = fmadd(mc, ox, ms * oy), across = fmadd(mc, oy, -ms * ox);
        const L u = abs(along) - min(abs(along), outer_off);
        const L r = rk + outer_r;
        near = select(coarse && (fmadd(u, u, across * across) <= r * r), one, near);
      }
    }
    prev = p;
  }

  /// Writes the verdicts of the lanes and returns the mask of lanes that certainly collide.
  FASTFRENET_HD lane_mask_t<L> write(std::size_t base) const {
    alignas(64) T h[lane_width<L>], nr[lane_width<L>];
    store(hit, h), store(near, nr);
    for (std::size_t j = 0; j < lane_width<L>; ++j) sp.verdict[base + j] = h[j] > T(0) ? 1 : (nr[j] > T(0) ? 2 : 0);
    return hit > zero;
  }
};

template <class L>
FASTFRENET_HD inline void obstacle_lanes(const BatchPointers& b, const GroupShape& shape, const GroupTable<lane_value_t<L>>& tab,
                           const EvaluationSettings& st, const ObstaclePointers& ob,
                           const ObstaclePoint<lane_value_t<L>>* points, std::size_t base, std::size_t lateral) {
  using T = lane_value_t<L>;
  constexpr std::size_t W = lane_width<L>;
  const std::size_t n = st.grid.points;
  const double dt = st.grid.dt;
  const L zero = broadcast<L>(T(0));
  const LateralLanes<L> lat = load_lateral<L>(b, lateral);
  const L hl = broadcast<L>(static_cast<T>(ob.half_length)), hw = broadcast<L>(static_cast<T>(ob.half_width));
  const L min_dist = broadcast<L>(static_cast<T>(ob.min_distance));
  const L min_maha = broadcast<L>(static_cast<T>(ob.min_mahalanobis));
  L prob = zero, dist = zero, maha = zero;
  const double horizon = st.grid.dt * static_cast<double>(n - 1);  // grid.horizon(), which is host-only
  ScreenAccumulator<L> screen(ob.screen != nullptr ? *ob.screen : ScreenPointers{});
  // The screen first (cheap): when every lane certainly collides, the terms are not needed (total_cost = inf).
  bool stopped = false;
  if (ob.screen != nullptr) {
    auto screen_point = [&](std::size_t i, L d, L du, L, bool parallel) FASTFRENET_INLINE {
      if (!screen.all_hit) screen.add(i, pose_at<L>(shape, tab, i, d, du, parallel));
    };
    visit_points<L>(b, shape, *tab.lateral, n, lateral, lat, screen_point);
    stopped = screen.all_hit;
  }

  auto point = [&](std::size_t i, L d, L du, L /*duu*/, bool parallel) FASTFRENET_INLINE {
    const Pose<L> p = pose_at<L>(shape, tab, i, d, du, parallel);
    // Trapezoid weight of point i; the Mahalanobis term also fades linearly to 0 at the horizon.
    const double w = (i == 0 || i + 1 == n) ? 0.5 * dt : dt;
    const double fade = 1.0 - static_cast<double>(i) * dt / horizon;
    const L wl = broadcast<L>(static_cast<T>(w));
    for (std::size_t o = 0; o < ob.obstacles; ++o) {
      const std::size_t k = o * ob.steps + i;
      if (!ob.present[k]) continue;
      const ObstaclePoint<T>& op = points[k];
      if (ob.terms[0]) prob = fmadd(wl, collision_probability(p.x, p.y, p.c, p.s, hl, hw, op), prob);
      if (ob.terms[1]) dist = fmadd(wl, inverse_squared_distance(p.x, p.y, op, min_dist), dist);
      if (ob.terms[2])
        maha = fmadd(broadcast<L>(static_cast<T>(w * fade)), inverse_mahalanobis(p.x, p.y, op, min_maha), maha);
    }
  };
  if (!stopped) visit_points<L>(b, shape, *tab.lateral, n, lateral, lat, point);

  const L inf = broadcast<L>(std::numeric_limits<T>::infinity());
  L terms[3] = {prob, dist, maha};
  L added = zero;
  if (stopped) {
    for (L& t : terms) t = inf;
    added = inf;
  } else {
    for (std::size_t t = 0; t < 3; ++t) added = fmadd(broadcast<L>(static_cast<T>(ob.weights[t])), terms[t], added);
  }
  if (ob.screen != nullptr) added = select(screen.write(base), inf, added);  // proven collisions sort last
  alignas(64) T tmp[W];
  for (std::size_t t = 0; t < 3; ++t) {
    store(terms[t], tmp);
    float* out = b.cost[soa::kNumKernelCostTerms + t] + base;
    for (std::size_t j = 0; j < W; ++j) out[j] = static_cast<float>(tmp[j]);
  }
  store(added, tmp);
  for (std::size_t j = 0; j < W; ++j) b.total_cost[base + j] += static_cast<double>(tmp[j]);
}

/// Runs `lanes(base, lateral)` for every vector of groups [g0, g1) that holds a feasible lane (the table of a
/// group is filled on its first such vector) and `skipped(base)` for the others.
template <class L, class Lanes, class Skipped>
inline void for_feasible_vectors(const BatchPointers& b, const ReferencePathView& path, const EvaluationSettings& st,
                                 bool skip_infeasible, std::size_t g0, std::size_t g1, Lanes&& lanes,
                                 Skipped&& skipped) {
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
      bool any_feasible = !skip_infeasible;
      for (std::size_t j = 0; j < W && !any_feasible; ++j) any_feasible = b.feasible[base + j] != 0;
      if (!any_feasible) {
        skipped(base);
        continue;
      }
      if (!table_filled) {
        shape = fill_group_table(b, g, path, st, true, time_basis, tab);
        table_filled = true;
      }
      lanes(shape, tab, base, b.group_lateral_begin[g] + base - begin);
    }
  }
}

/// The obstacle stage (and the screen, when ob.screen is set) for groups [g0, g1) with lane type L.
template <class L>
inline void obstacle_groups(const BatchPointers& b, const ReferencePathView& path, const EvaluationSettings& st,
                            const ObstaclePointers& ob, std::size_t g0, std::size_t g1) {
  using T = lane_value_t<L>;
  constexpr std::size_t W = lane_width<L>;
  // The obstacles' per-step values in the lane precision, once per call (shared by every trajectory).
  std::vector<ObstaclePoint<T>> points(ob.obstacles * ob.steps);
  for (std::size_t k = 0; k < points.size(); ++k)
    points[k] = {static_cast<T>(ob.x[k]),      static_cast<T>(ob.y[k]),      static_cast<T>(ob.cov_xx[k]),
                 static_cast<T>(ob.cov_xy[k]), static_cast<T>(ob.cov_yy[k]), static_cast<T>(ob.inv_xx[k]),
                 static_cast<T>(ob.inv_xy[k]), static_cast<T>(ob.inv_yy[k]), static_cast<T>(ob.reach[k])};
  for_feasible_vectors<L>(
      b, path, st, ob.skip_infeasible, g0, g1,
      [&](const GroupShape& shape, const GroupTable<T>& tab, std::size_t base, std::size_t lateral) {
        obstacle_lanes<L>(b, shape, tab, st, ob, points.data(), base, lateral);
      },
      [&](std::size_t base) {  // all infeasible: the terms stay 0 (the batch may be reused: write them)
        for (std::size_t t = 0; t < 3; ++t)
          for (std::size_t j = 0; j < W; ++j) b.cost[soa::kNumKernelCostTerms + t][base + j] = 0.0f;
        if (ob.screen != nullptr)
          for (std::size_t j = 0; j < W; ++j) ob.screen->verdict[base + j] = 2;
      });
}

/// The collision screen alone for groups [g0, g1).
template <class L>
inline void screen_groups(const BatchPointers& b, const ReferencePathView& path, const EvaluationSettings& st,
                          const ScreenPointers& sp, std::size_t g0, std::size_t g1) {
  using T = lane_value_t<L>;
  constexpr std::size_t W = lane_width<L>;
  for_feasible_vectors<L>(
      b, path, st, true, g0, g1,
      [&](const GroupShape& shape, const GroupTable<T>& tab, std::size_t base, std::size_t lateral) {
        const LateralLanes<L> lat = load_lateral<L>(b, lateral);
        ScreenAccumulator<L> screen(sp);
        auto point = [&](std::size_t i, L d, L du, L, bool parallel) FASTFRENET_INLINE {
          if (!screen.all_hit) screen.add(i, pose_at<L>(shape, tab, i, d, du, parallel));
        };
        visit_points<L>(b, shape, *tab.lateral, st.grid.points, lateral, lat, point);
        screen.write(base);
      },
      [&](std::size_t base) {
        for (std::size_t j = 0; j < W; ++j) sp.verdict[base + j] = 2;
      });
}

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET
