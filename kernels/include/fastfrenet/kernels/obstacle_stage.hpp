#pragma once
/// \file
/// The obstacle stage over groups of a TrajectoryBatch (lane-generic): rebuilds each trajectory's Cartesian pose per
/// point with the fused kernel's own walk (visit_points) and transform, integrates the obstacle terms of
/// obstacle_terms.hpp against the obstacles that can matter there (obstacle_near.hpp) and, optionally in the same
/// pass, runs the collision screen (collision_screen.hpp). Per-point poses are never stored.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "fastfrenet/kernels/batch_pointers.hpp"
#include "fastfrenet/kernels/collision_screen.hpp"
#include "fastfrenet/kernels/obstacle_near.hpp"
#include "fastfrenet/kernels/obstacle_terms.hpp"
#include "fastfrenet/kernels/owner_boxes.hpp"
#include "fastfrenet/kernels/pipeline.hpp"

namespace fastfrenet::kernels::FASTFRENET_TARGET {

/// Nothing to do before a part of the work (obstacle_lanes: the lists are ready, or there are none).
struct ListsReady {
  FASTFRENET_HD void operator()(unsigned /*GroupNear's lists*/) const {}
};

/// What the screen's hit tests, run first on their own, did for a vector (obstacle_lanes).
enum class HitsFirst : unsigned char { not_run, stopped, in_vain };

/// The obstacle terms (and, with ob.screen, the collision screen) of one vector of lanes. With `near` (GroupNear)
/// only the obstacles and screen disks (inner and outer) that can matter at a point are tested, and the pose is not
/// rebuilt where nothing can: the results are the same as without. `need(parts)` runs before the lists of `parts`
/// (kOuterLists, kObstacleLists) are read (the stage builds a group's lists then: most vectors of a
/// search stop after the screen's hit tests); the inner lists must be ready. `hits_first`: with want_terms, run the
/// hit tests alone first (below); the result says what they did, so that a caller can stop asking for them where
/// they keep being in vain (then the whole screen runs twice as long for the hits).
template <class L, class Need = ListsReady>
FASTFRENET_HD inline HitsFirst obstacle_lanes(const BatchPointers& b, const GroupShape& shape, const GroupTable<lane_value_t<L>>& tab,
                           const EvaluationSettings& st, const ObstaclePointers& ob,
                           const ObstaclePoint<lane_value_t<L>>* points, std::size_t base, std::size_t lateral,
                           const NearLists& near = {}, Need&& need = {}, bool hits_first = true) {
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
  screen.counters = ob.counters;
  // The screen first (cheap): when every lane certainly collides, the terms are not needed (total_cost = inf).
  bool stopped = false;
  // Where some lanes do not want their terms (ObstaclePointers::want_terms), the hit tests alone first: if they
  // prove every lane that does, the vector stops there (below) and the outer disks, which only tell the other
  // lanes' verdicts, are not needed; else the whole screen runs as without.
  // Whether a lane that wants its terms is not among `hit`'s.
  const auto asked_left = [&](L hit) {
    alignas(64) T h[W];
    store(hit, h);
    bool left = false;
    for (std::size_t j = 0; j < W; ++j) left = left || (ob.want_terms[base + j] != 0 && !(h[j] > T(0)));
    return left;
  };
  bool hits_known = false;
  HitsFirst first = HitsFirst::not_run;
  if (hits_first && ob.screen != nullptr && near.inner != nullptr && ob.want_terms != nullptr) {
    ScreenAccumulator<L> hits(*ob.screen);
    hits.hits_only = true, hits.counters = ob.counters;
    ScreenWalk<L> walk{hits, shape, tab, near, zero, zero};
    visit_points_where<L>(shape, *tab.lateral, n, lat, walk, [&](std::size_t i) { return !hits.all_hit && walk.wanted(i, n); });
    if (hits.all_hit || !asked_left(hits.hit)) screen.hit = hits.hit, screen.all_hit = hits.all_hit, hits_known = true;
    first = hits_known ? HitsFirst::stopped : HitsFirst::in_vain;
  }
  if (ob.screen != nullptr && !hits_known) {
    if (near.inner != nullptr) {
      need(kOuterLists);
      ScreenWalk<L> walk{screen, shape, tab, near, zero, zero};
      visit_points_where<L>(shape, *tab.lateral, n, lat, walk,
                            [&](std::size_t i) { return !screen.all_hit && walk.wanted(i, n); });
    } else {
      auto screen_point = [&](std::size_t i, L d, L du, L, bool parallel) FASTFRENET_INLINE {
        if (!screen.all_hit) screen.add(i, pose_at<L>(shape, tab, i, d, du, parallel));
      };
      visit_points<L>(shape, *tab.lateral, n, lat, screen_point);
    }
  }
  if (ob.screen != nullptr) {
    stopped = screen.all_hit;
    if (stopped && ob.counters != nullptr) ++ob.counters->vectors_proven_colliding;
  }
  const L inf = broadcast<L>(std::numeric_limits<T>::infinity());
  // The lanes the screen proved colliding: their total cost is +inf whatever the terms, which read +inf too (as a
  // vector's whose every lane is proven, and as in one-lane backends).
  const auto proven = screen.hit > zero;
  // Where no lane that is left wants its terms (a search that needs the exact costs of its cheapest candidates
  // only, and those were proven colliding), the screen's verdicts on the proven lanes are all it needs.
  if (!stopped && ob.screen != nullptr && ob.want_terms != nullptr && !asked_left(screen.hit)) {
    alignas(64) T h[W];
    store(screen.hit, h);
    for (std::size_t j = 0; j < W; ++j) {
      if (!(h[j] > T(0))) continue;
      ob.screen->verdict[base + j] = 1;  // ScreenVerdict::hit
      b.total_cost[base + j] = std::numeric_limits<double>::infinity();
      for (std::size_t t = 0; t < 3; ++t) b.cost[soa::kNumKernelCostTerms + t][base + j] = std::numeric_limits<float>::infinity();
    }
    ob.screened_only[base / W] = 1;
    return first;
  }

  // Without the distance terms only the obstacles near a point need its pose.
  const bool every_obstacle = near.obstacle == nullptr || ob.terms[1] || ob.terms[2];
  // The collision probability's quadratures wait in a small queue and run back to back (independent of each other:
  // the CPU overlaps them, where one call's setup and quadrature form one long dependent chain); the terms are
  // then summed in their original order, so the result is the same as calling collision_probability in place.
  // Culled calls add exactly 0 and are left out. Scalar lanes (the reference, CUDA threads) queue nothing.
  constexpr std::size_t kQueue = is_scalar_lane<L> ? 1 : 16;
  ProbabilityQuadrature<L> queue[kQueue];
  L queued_weight[kQueue];
  bool queued_job[kQueue];
  std::size_t queued = 0;
  auto flush = [&]() FASTFRENET_INLINE {
    for (std::size_t j = 0; j < queued; ++j)
      if (queued_job[j]) queue[j].partial = collision_probability_quadrature(queue[j], hl);
    for (std::size_t j = 0; j < queued; ++j) prob = fmadd(queued_weight[j], queue[j].partial, prob);
    queued = 0;
  };
  auto point = [&](std::size_t i, L d, L du, L /*duu*/, bool parallel) FASTFRENET_INLINE {
    const std::uint32_t o0 = every_obstacle ? 0u : near.obstacle_begin[i];
    const std::uint32_t o1 = every_obstacle ? static_cast<std::uint32_t>(ob.obstacles) : near.obstacle_begin[i + 1];
    if (o0 == o1) return;
    const Pose<L> p = pose_at<L>(shape, tab, i, d, du, parallel);
    // Trapezoid weight of point i; the Mahalanobis term also fades linearly to 0 at the horizon.
    const double w = (i == 0 || i + 1 == n) ? 0.5 * dt : dt;
    const double fade = 1.0 - static_cast<double>(i) * dt / horizon;
    if (ob.counters != nullptr) ++ob.counters->vector_points;
    const L wl = broadcast<L>(static_cast<T>(w));
    for (std::uint32_t oo = o0; oo < o1; ++oo) {
      const std::size_t o = every_obstacle ? oo : near.obstacle[oo];
      const std::size_t k = o * ob.steps + i;
      if (!ob.present[k]) continue;
      const ObstaclePoint<T>& op = points[k];
      if (ob.terms[0]) {
        ProbabilityQuadrature<L>& q = queue[queued];
        const bool job = collision_probability_setup(p.x, p.y, p.c, p.s, hl, hw, op, q,
                                                     ob.counters != nullptr ? ob.counters->obstacle + o : nullptr);
        if (job || any_lane<L>(q.partial > zero)) {
          queued_weight[queued] = wl, queued_job[queued] = job;
          if (++queued == kQueue) flush();
        }
      }
      if (ob.terms[1]) dist = fmadd(wl, inverse_squared_distance(p.x, p.y, op, min_dist), dist);
      if (ob.terms[2])
        maha = fmadd(broadcast<L>(static_cast<T>(w * fade)), inverse_mahalanobis(p.x, p.y, op, min_maha), maha);
    }
  };
  if (!stopped) {
    need(kObstacleLists);
    visit_points_where<L>(shape, *tab.lateral, n, lat, point, [&](std::size_t i) {
      return every_obstacle || near.obstacle_begin[i] != near.obstacle_begin[i + 1];
    });
    flush();
  }

  L terms[3] = {prob, dist, maha};
  L added = zero;
  if (stopped) {
    for (L& t : terms) t = inf;
    added = inf;
  } else {
    for (std::size_t t = 0; t < 3; ++t) added = fmadd(broadcast<L>(static_cast<T>(ob.weights[t])), terms[t], added);
    for (L& t : terms) t = select(proven, inf, t);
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
  return first;
}

/// Runs `lanes(base, lateral)` for every vector of groups [g0, g1) that holds a feasible lane (the table of a
/// group is filled on its first such vector, then `table_ready(shape, tab, g)` runs) and `skipped(base)` for the others.
/// With `groups`, [g0, g1) index that list of groups instead; with `vectors`, only the vectors k (slots [k W,
/// (k + 1) W)) whose entry is nonzero run (the others are left as they are).
template <class L, class Lanes, class Skipped, class TableReady>
inline void for_feasible_vectors(const BatchPointers& b, const ReferencePathView& path, const EvaluationSettings& st,
                                 bool skip_infeasible, std::size_t g0, std::size_t g1, Lanes&& lanes,
                                 Skipped&& skipped, TableReady&& table_ready, const std::uint32_t* groups = nullptr,
                                 const std::uint8_t* vectors = nullptr) {
  using T = lane_value_t<L>;
  constexpr std::size_t W = lane_width<L>;
  LateralBasis<T> time_basis;
  fill_time_basis(b, st, time_basis);
  GroupTable<T> tab;
  for (std::size_t k = g0; k < g1; ++k) {
    const std::size_t g = groups != nullptr ? groups[k] : k;
    const std::size_t begin = b.group_slot_begin[g];
    const std::size_t end = begin + b.group_count[g];
    bool table_filled = false;
    GroupShape shape{};
    for (std::size_t base = begin; base < end; base += W) {
      if (vectors != nullptr && vectors[base / W] == 0) continue;
      bool any_feasible = !skip_infeasible;
      for (std::size_t j = 0; j < W && !any_feasible; ++j) any_feasible = b.feasible[base + j] != 0;
      if (!any_feasible) {
        skipped(base);
        continue;
      }
      if (!table_filled) {
        shape = fill_group_table(b, g, path, st, true, time_basis, tab);
        table_filled = true;
        table_ready(shape, tab, g);
      }
      lanes(shape, tab, base, b.group_lateral_begin[g] + base - begin);
    }
  }
}

/// The obstacle stage (and the screen, when ob.screen is set) for groups [g0, g1) (of ob.groups when set) with lane
/// type L.
template <class L>
inline void obstacle_groups(const BatchPointers& b, const ReferencePathView& path, const EvaluationSettings& st,
                            const ObstaclePointers& ob, std::size_t g0, std::size_t g1) {
  using T = lane_value_t<L>;
  constexpr std::size_t W = lane_width<L>;
  // The obstacles' per-step values in the lane precision, once per call (shared by every trajectory) and only
  // once some vector needs its terms (with a screen most of a search's vectors stop after it).
  const std::size_t point_count = ob.obstacles * ob.steps;
  const std::unique_ptr<ObstaclePoint<T>[]> points(new ObstaclePoint<T>[point_count > 0 ? point_count : 1]);
  bool converted = false;
  auto convert = [&] {
    for (std::size_t k = 0; k < point_count; ++k)
      points[k] = {static_cast<T>(ob.x[k]),      static_cast<T>(ob.y[k]),      static_cast<T>(ob.cov_xx[k]),
                   static_cast<T>(ob.cov_xy[k]), static_cast<T>(ob.cov_yy[k]), static_cast<T>(ob.inv_xx[k]),
                   static_cast<T>(ob.inv_xy[k]), static_cast<T>(ob.inv_yy[k]), static_cast<T>(ob.reach[k])};
    converted = true;
  };
  if (ob.screen == nullptr) convert();
  OwnerBoxes local;  // once per call when the caller gives them (evaluate_obstacle_costs does)
  if (ob.boxes == nullptr) local.build(&ob, ob.screen);
  const OwnerBoxes& boxes = ob.boxes != nullptr ? *ob.boxes : local;
  GroupNear<T> near;
  LateralBoundsCache bounds;
  near.reserve(st.grid.points, &ob, ob.screen);
  const NearLists lists = near.view(true, ob.screen != nullptr);
  // With a screen a group's inner-disk lists are built with its table, its outer-disk and obstacle lists when a
  // vector first needs them (a search's vectors mostly stop after the hit tests).
  LateralBoundsCache::Bounds group_bounds;
  unsigned listed = 0;  // GroupNear's parts built for the current group
  // The hit tests first while they stop vectors often enough (where the cheapest candidates mostly pass, as in
  // the closed loop, they are a second walk for nothing).
  std::size_t hits_first_stopped = 0, hits_first_in_vain = 0;
  for_feasible_vectors<L>(
      b, path, st, ob.skip_infeasible, g0, g1,
      [&](const GroupShape& shape, const GroupTable<T>& tab, std::size_t base, std::size_t lateral) {
        if (ob.counters != nullptr) ++ob.counters->vectors;
        const HitsFirst first = obstacle_lanes<L>(b, shape, tab, st, ob, points.get(), base, lateral, lists, [&](unsigned parts) {
          if ((parts & kObstacleLists) != 0 && !converted) convert();
          if ((listed & parts) == parts) return;
          near.build(tab, st.grid.points, &ob, ob.screen, boxes, group_bounds.d_max, group_bounds.step_max,
                     parts & ~listed);
          listed |= parts;
        }, hits_first_in_vain <= 2 * hits_first_stopped + 1);
        hits_first_stopped += first == HitsFirst::stopped, hits_first_in_vain += first == HitsFirst::in_vain;
      },
      [&](std::size_t base) {  // all infeasible: the terms stay 0 (the batch may be reused: write them)
        if (ob.counters != nullptr) ++ob.counters->vectors, ++ob.counters->vectors_infeasible;
        for (std::size_t t = 0; t < 3; ++t)
          for (std::size_t j = 0; j < W; ++j) b.cost[soa::kNumKernelCostTerms + t][base + j] = 0.0f;
        if (ob.screen != nullptr)
          for (std::size_t j = 0; j < W; ++j) ob.screen->verdict[base + j] = 2;
      },
      [&](const GroupShape& shape, const GroupTable<T>& tab, std::size_t g) {
        if (ob.counters != nullptr) ++ob.counters->groups;
        group_bounds = bounds.get<L>(b, shape, tab, g, st.grid.points);
        listed = ob.screen == nullptr ? kAllLists : kInnerLists;
        near.build(tab, st.grid.points, &ob, ob.screen, boxes, group_bounds.d_max, group_bounds.step_max, listed);
      },
      ob.groups, ob.vectors);
}

/// The collision screen alone for groups [g0, g1).
template <class L>
inline void screen_groups(const BatchPointers& b, const ReferencePathView& path, const EvaluationSettings& st,
                          const ScreenPointers& sp, std::size_t g0, std::size_t g1) {
  using T = lane_value_t<L>;
  constexpr std::size_t W = lane_width<L>;
  OwnerBoxes local;
  if (sp.boxes == nullptr) local.build(nullptr, &sp);
  const OwnerBoxes& boxes = sp.boxes != nullptr ? *sp.boxes : local;
  GroupNear<T> near;
  LateralBoundsCache bounds;
  near.reserve(st.grid.points, nullptr, &sp);
  const NearLists lists = near.view(false, true);
  for_feasible_vectors<L>(
      b, path, st, true, g0, g1,
      [&](const GroupShape& shape, const GroupTable<T>& tab, std::size_t base, std::size_t lateral) {
        const LateralLanes<L> lat = load_lateral<L>(b, lateral);
        ScreenAccumulator<L> screen(sp);
        ScreenWalk<L> walk{screen, shape, tab, lists, broadcast<L>(T(0)), broadcast<L>(T(0))};
        visit_points_where<L>(shape, *tab.lateral, st.grid.points, lat, walk,
                              [&](std::size_t i) { return !screen.all_hit && walk.wanted(i, st.grid.points); });
        screen.write(base);
      },
      [&](std::size_t base) {
        for (std::size_t j = 0; j < W; ++j) sp.verdict[base + j] = 2;
      },
      [&](const GroupShape& shape, const GroupTable<T>& tab, std::size_t g) {
        const LateralBoundsCache::Bounds& lb = bounds.get<L>(b, shape, tab, g, st.grid.points);
        near.build(tab, st.grid.points, nullptr, &sp, boxes, lb.d_max, lb.step_max);
      });
}

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET
