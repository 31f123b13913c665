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
#include "fastfrenet/kernels/owner_boxes.hpp"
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

/// Which obstacles and which inner screen disks can matter at each point of one group, whatever its lanes: every
/// lane's centre lies on the reference normal at p_r(s(t_i)) (pose_at), so its distance to a point q is at least
/// a = |(q - p_r) . t_r|, the same for every lane of the group. Where a exceeds an obstacle's reach plus the ego's
/// circumradius, collision_probability culls every lane by its first test (returns exactly 0); where it exceeds an
/// inner disk's radius plus the ego's half length, that disk meets no lane's capsule. The lists keep the others,
/// so the per-lane code runs only for them and the results are the same bit for bit (the skipped terms add 0).
/// The margin covers the rounding of the lane precision (the lanes' poses are computed in T).
/// Margin (m) by which a scalar bound must exceed a lane test's threshold near (x, y) to decide it for certain: a
/// centimetre plus many units in the last place of the lane precision T there (the lanes compute in T).
template <class T>
FASTFRENET_HD inline double rounding_margin(double x, double y) {
  const double scale = (x < 0 ? -x : x) + (y < 0 ? -y : y) + 1.0;
  return 0.01 + 64.0 * static_cast<double>(std::numeric_limits<T>::epsilon()) * scale;
}

/// GroupNear's lists as plain pointers (what the lane code reads; null: test everything).
struct NearLists {
  const std::uint32_t *obstacle_begin = nullptr, *obstacle = nullptr, *inner_begin = nullptr, *inner = nullptr;
  const std::uint32_t *outer_begin = nullptr, *outer = nullptr;  ///< per interval: the outer disks to test
};

template <class T>
struct GroupNear {
  std::vector<std::uint32_t> obstacle_begin, obstacle;  ///< per point i: [obstacle_begin[i], obstacle_begin[i + 1])
  std::vector<std::uint32_t> inner_begin, inner;        ///< per point i: indices of the screen's inner disks
  std::vector<std::uint32_t> outer_begin, outer;        ///< per interval: indices of the screen's outer disks
  std::vector<std::uint32_t> near_owner;                ///< scratch: the owners near the group in a chunk
  std::vector<OwnerBoxes::Box> corridor;                ///< scratch: the group's corridor box per chunk
  std::vector<double> margin, dc_bound;                 ///< scratch: per point, per interval

  void reserve(std::size_t points, const ObstaclePointers* ob, const ScreenPointers* sp) {
    obstacle_begin.assign(points + 1, 0), inner_begin.assign(points + 1, 0);
    if (ob != nullptr) obstacle.resize(points * ob->obstacles), near_owner.reserve(ob->obstacles);
    if (sp != nullptr) {
      inner.resize(sp->inner_begin[sp->steps]);
      outer_begin.assign(sp->intervals + 1, 0), outer.resize(sp->outer_begin[sp->intervals]);
      near_owner.reserve(std::max<std::size_t>(near_owner.capacity(), sp->owners));
    }
  }

  /// Builds the lists of a group whose table holds the reference pose (with_pose) and whose lanes satisfy
  /// |d| <= d_max and |d_i - d_{i-1}| <= step_max at every point (lateral_bounds; infinite: no such bound).
  ///
  /// Obstacle terms at point i: kept where |a| <= reach + box_r (a: the mean's position along the reference tangent
  /// at p_r(i), a lower bound of its distance to every lane's centre, which lies on the normal there).
  /// Inner disks at step i: kept where |a| <= r + half_length (the capsule reaches no farther from the centre).
  /// Outer disks of the interval [i-1, i]: a lane's test (ScreenAccumulator::add) is coarse-near a disk (centre q,
  /// radius r) only if |m - q| <= r + half_move + box_r, with m the midpoint of its centres c_{i-1}, c_i and
  /// half_move = (|dc| + o |h_i - h_{i-1}|) / 2 <= (|dc| + 2 o) / 2. As |m - q| >= |c_j - q| - |dc| / 2 >= |a_j| - |dc| / 2
  /// for both ends j, it can be near only if max_j |a_j| <= r + box_r + |dc| + o, where
  /// |dc| <= |p_r(i) - p_r(i-1)| + step_max + d_max |theta_r(i) - theta_r(i-1)|.
  /// Before that, per chunk of steps (OwnerBoxes), the obstacles are dropped whose box lies farther than these
  /// radii from the box of the group's corridor in the chunk (p_r over its points, and the next one, grown by
  /// d_max): every lane centre of those points lies in the corridor box.
  void build(const GroupTable<T>& tab, std::size_t n, const ObstaclePointers* ob, const ScreenPointers* sp,
             const OwnerBoxes& boxes, double d_max, double step_max) {
    constexpr std::size_t C = OwnerBoxes::kChunk;
    const bool bounded = d_max < 1e300 && step_max < 1e300;  // false for NaN and inf
    // The corridor box of chunk c: points [c C, (c + 1) C] (the last one closes the chunk's last interval).
    const std::size_t chunks = OwnerBoxes::chunks_of(n);
    corridor.assign(chunks, OwnerBoxes::Box{});
    margin.resize(n);
    double slack = 0.0;
    for (std::size_t i = 0; i < n; ++i) margin[i] = rounding_margin<T>(tab.x_r[i], tab.y_r[i]), slack = std::max(slack, margin[i]);
    for (std::size_t c = 0; c < chunks; ++c)
      for (std::size_t i = c * C; i <= std::min((c + 1) * C, n - 1); ++i)
        corridor[c].add(tab.x_r[i], tab.y_r[i], bounded ? d_max : 0.0);
    // The owners of a family whose chunk-c box comes within `grow` of the corridor there (every owner without
    // finite lateral bounds).
    auto near_in_chunk = [&](const std::vector<OwnerBoxes::Box>& box, std::size_t owner_chunks, std::size_t owners,
                             std::size_t c, double grow) {
      near_owner.clear();
      const OwnerBoxes::Box& g = corridor[std::min(c, chunks - 1)];
      for (std::size_t o = 0; o < owners; ++o)
        if (!bounded || !box[o * owner_chunks + c].apart(g.x_lo, g.x_hi, g.y_lo, g.y_hi, grow + slack))
          near_owner.push_back(static_cast<std::uint32_t>(o));
    };

    if (ob != nullptr) {
      const double box_r = std::sqrt(ob->half_length * ob->half_length + ob->half_width * ob->half_width);
      std::uint32_t no = 0;
      for (std::size_t i = 0; i < n; ++i) {
        if (i % C == 0) near_in_chunk(boxes.obstacle, boxes.obstacle_chunks, ob->obstacles, i / C, box_r);
        obstacle_begin[i] = no;
        if (near_owner.empty()) continue;
        const double xr = tab.x_r[i], yr = tab.y_r[i], cr = tab.cos_r[i], sr = tab.sin_r[i];
        const double margin_i = margin[i];
        for (const std::uint32_t o : near_owner) {
          const std::size_t k = o * ob->steps + i;
          if (!ob->present[k]) continue;
          const double along = (ob->x[k] - xr) * cr + (ob->y[k] - yr) * sr;
          if ((along < 0 ? -along : along) <= ob->reach[k] + box_r + margin_i) obstacle[no++] = o;
        }
      }
      obstacle_begin[n] = no;
    }
    if (sp == nullptr) return;
    const double hl = sp->half_length, hw = sp->half_width;
    const double box_r = std::sqrt(hl * hl + hw * hw), offset = 2.0 * hl / 3.0;
    const bool owned = boxes.screen_owned();
    // Inner disks.
    std::uint32_t ni = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (owned && i % C == 0) near_in_chunk(boxes.inner, boxes.inner_chunks, sp->owners, i / C, hl);
      inner_begin[i] = ni;
      if (owned && near_owner.empty()) continue;
      const double xr = tab.x_r[i], yr = tab.y_r[i], cr = tab.cos_r[i], sr = tab.sin_r[i];
      const double margin_i = margin[i];
      auto test = [&](std::uint32_t k) {
        const double along = (sp->inner_x[k] - xr) * cr + (sp->inner_y[k] - yr) * sr;
        if ((along < 0 ? -along : along) <= sp->inner_r[k] + hl + margin_i) inner[ni++] = k;
      };
      if (owned) {
        for (const std::uint32_t o : near_owner) {
          const std::uint32_t* r = &boxes.inner_range[2 * (o * sp->steps + i)];
          for (std::uint32_t k = r[0]; k < r[1]; ++k) test(k);
        }
      } else {
        for (std::uint32_t k = sp->inner_begin[i]; k < sp->inner_begin[i + 1]; ++k) test(k);
      }
    }
    inner_begin[n] = ni;
    // Outer disks.
    // The bound on |dc| per interval (independent square roots: one pass).
    dc_bound.resize(sp->intervals);
    for (std::size_t iv = 0; iv < sp->intervals; ++iv) {
      const std::size_t i1 = n > 1 ? iv + 1 : 0, i0 = n > 1 ? iv : 0;
      const double dx = tab.x_r[i1] - tab.x_r[i0], dy = tab.y_r[i1] - tab.y_r[i0];
      const double dth = tab.theta_r[i1] - tab.theta_r[i0];
      dc_bound[iv] = std::sqrt(dx * dx + dy * dy) + step_max + d_max * (dth < 0 ? -dth : dth);
    }
    std::uint32_t nq = 0;
    for (std::size_t iv = 0; iv < sp->intervals; ++iv) {
      if (owned && iv % C == 0) {
        double dc_chunk = 0.0;
        for (std::size_t j = iv; j < std::min(iv + C, sp->intervals); ++j) dc_chunk = std::max(dc_chunk, dc_bound[j]);
        near_in_chunk(boxes.outer, boxes.outer_chunks, sp->owners, iv / C, box_r + dc_chunk + offset);
      }
      outer_begin[iv] = nq;
      if (owned && near_owner.empty()) continue;
      const std::size_t i1 = n > 1 ? iv + 1 : 0, i0 = n > 1 ? iv : 0;
      const double dc = dc_bound[iv];
      const double margin_i = margin[i1];
      auto test = [&](std::uint32_t k) {
        if (bounded) {
          const double qx = sp->outer_x[k], qy = sp->outer_y[k];
          const double a1 = (qx - tab.x_r[i1]) * tab.cos_r[i1] + (qy - tab.y_r[i1]) * tab.sin_r[i1];
          const double a0 = (qx - tab.x_r[i0]) * tab.cos_r[i0] + (qy - tab.y_r[i0]) * tab.sin_r[i0];
          const double a = std::max(a1 < 0 ? -a1 : a1, a0 < 0 ? -a0 : a0);
          if (a > sp->outer_r[k] + box_r + dc + offset + margin_i) return;
        }
        outer[nq++] = k;
      };
      if (owned) {
        for (const std::uint32_t o : near_owner) {
          const std::uint32_t* r = &boxes.outer_range[2 * (o * sp->intervals + iv)];
          for (std::uint32_t k = r[0]; k < r[1]; ++k) test(k);
        }
      } else {
        for (std::uint32_t k = sp->outer_begin[iv]; k < sp->outer_begin[iv + 1]; ++k) test(k);
      }
    }
    outer_begin[sp->intervals] = nq;
  }

  NearLists view(bool obstacles, bool screen) const {
    NearLists v;
    if (obstacles) v.obstacle_begin = obstacle_begin.data(), v.obstacle = obstacle.data();
    if (screen) {
      v.inner_begin = inner_begin.data(), v.inner = inner.data();
      v.outer_begin = outer_begin.data(), v.outer = outer.data();
    }
    return v;
  }
};

/// Bounds of the lateral offsets of every lane of group g (padding lanes included): the largest |d| at any point
/// and the largest change of d between neighbouring points (for GroupNear::build_outer). One walk over the group's
/// vectors computing d only; infinite when some lane is not finite.
template <class L>
inline void lateral_bounds(const BatchPointers& b, const GroupShape& shape, const GroupTable<lane_value_t<L>>& tab,
                           std::size_t g, std::size_t n, double& d_max, double& step_max) {
  using T = lane_value_t<L>;
  constexpr std::size_t W = lane_width<L>;
  const L zero = broadcast<L>(T(0));
  L dm = zero, sm = zero;
  lane_mask_t<L> finite = zero == zero;
  const std::size_t count = b.group_count[g];
  for (std::size_t off = 0; off < count; off += W) {
    const std::size_t lateral = b.group_lateral_begin[g] + off;
    const LateralLanes<L> lat = load_lateral<L>(b, lateral);
    L prev = zero;
    auto point = [&](std::size_t i, L d, L, L, bool) FASTFRENET_INLINE {
      finite = finite && (abs(d) < broadcast<L>(std::numeric_limits<T>::max()));
      dm = max(dm, abs(d));
      if (i > 0) sm = max(sm, abs(d - prev));
      prev = d;
    };
    visit_points<L>(b, shape, *tab.lateral, n, lateral, lat, point);
  }
  const bool ok = all_lanes<L>(finite);
  d_max = ok ? static_cast<double>(reduce_max_lanes(dm)) : std::numeric_limits<double>::infinity();
  step_max = ok ? static_cast<double>(reduce_max_lanes(sm)) : std::numeric_limits<double>::infinity();
}

/// lateral_bounds of the last group asked for, reused by the next group on the same lateral slots with the same
/// shape: in time mode every group of one t1 shares its lateral polynomials (fill_batch), so their bounds agree.
struct LateralBoundsCache {
  struct Bounds {
    double d_max = 0.0, step_max = 0.0;
  };
  template <class L>
  const Bounds& get(const BatchPointers& b, const GroupShape& shape, const GroupTable<lane_value_t<L>>& tab,
                    std::size_t g, std::size_t n) {
    const std::size_t key[5] = {b.group_lateral_begin[g], b.group_count[g], shape.n_poly, shape.exact_end ? 1u : 0u,
                                shape.arc_mode ? 1u : 0u};
    if (!valid || !std::equal(key, key + 5, last)) {
      lateral_bounds<L>(b, shape, tab, g, n, bounds.d_max, bounds.step_max);
      std::copy(key, key + 5, last);
      valid = !shape.arc_mode;  // arc mode: the basis is the group's own
    }
    return bounds;
  }

 private:
  bool valid = false;
  std::size_t last[5] = {};
  Bounds bounds;
};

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
  double box_radius = std::sqrt(sp.half_length * sp.half_length + sp.half_width * sp.half_width);
  L box_r = broadcast<L>(static_cast<T>(box_radius));
  L hit = zero, near = zero;
  /// From this many outer disks in an interval on, a scalar prefilter runs first (below it costs more than it saves).
  static constexpr std::uint32_t kOuterPrefilter = 4;
  Pose<L> prev{zero, zero, zero, zero};
  bool all_hit = false;  ///< every lane collides: nothing left to learn
  ObstacleStageCounters* counters = nullptr;  ///< profiling only

  FASTFRENET_HD explicit ScreenAccumulator(const ScreenPointers& p) : sp(p) {}

  /// Lanes already hit or near need no outer test (they cannot be clear any more); once none needs it, the poses
  /// matter only at steps with inner disks nearby.
  FASTFRENET_HD bool outer_needed() const { return !all_lanes<L>((hit > zero) || (near > zero)); }

  /// Step i's tests for the pose p; `inner` / `inner_end` and `outer` / `outer_end`: the inner disks of step i and
  /// the outer disks of the interval ending at i to test (GroupNear), null for all of them.
  FASTFRENET_HD FASTFRENET_INLINE void add(std::size_t i, const Pose<L>& p, const std::uint32_t* inner = nullptr,
                                           const std::uint32_t* inner_end = nullptr,
                                           const std::uint32_t* outer_list = nullptr,
                                           const std::uint32_t* outer_end = nullptr) {
    const bool outer = outer_needed();
    // Certain overlap at step i: the ego's capsule meets an obstacle's inner disk.
    const std::uint32_t k0 = inner != nullptr ? 0u : sp.inner_begin[i];
    const std::uint32_t k1 = inner != nullptr ? static_cast<std::uint32_t>(inner_end - inner) : sp.inner_begin[i + 1];
    if (counters != nullptr) ++counters->screen_points, counters->screen_inner_tests += k1 - k0;
    for (std::uint32_t kk = k0; kk < k1; ++kk) {
      const std::uint32_t k = inner != nullptr ? inner[kk] : kk;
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
    if (outer && (i > 0 || sp.intervals == sp.steps)) {
      const std::size_t iv = i > 0 ? i - 1 : 0;
      const Pose<L> b = i > 0 ? prev : p;
      const L half_move = half * fmadd(outer_off, sqrt_lanes(fmadd(p.c - b.c, p.c - b.c, (p.s - b.s) * (p.s - b.s))),
                                       sqrt_lanes(fmadd(p.x - b.x, p.x - b.x, (p.y - b.y) * (p.y - b.y))));
      const L mx = (p.x + b.x) * half, my = (p.y + b.y) * half, mc = (p.c + b.c) * half, ms = (p.s + b.s) * half;
      // With many disks in the interval, first a scalar test per disk against the box around the lanes' midpoints
      // with the largest half_move: a disk farther than that fails the coarse test in every lane (same verdicts).
      const std::uint32_t k0 = outer_list != nullptr ? 0u : sp.outer_begin[iv];
      const std::uint32_t k1 = outer_list != nullptr ? static_cast<std::uint32_t>(outer_end - outer_list) : sp.outer_begin[iv + 1];
      const bool prefilter = k1 - k0 >= kOuterPrefilter;
      double x_lo = 0, x_hi = 0, y_lo = 0, y_hi = 0, reach = 0;
      if (prefilter) {
        x_lo = reduce_min_lanes(mx), x_hi = reduce_max_lanes(mx), y_lo = reduce_min_lanes(my), y_hi = reduce_max_lanes(my);
        reach = static_cast<double>(reduce_max_lanes(half_move)) + box_radius;
      }
      for (std::uint32_t kk = k0; kk < k1; ++kk) {
        const std::uint32_t k = outer_list != nullptr ? outer_list[kk] : kk;
        if (prefilter) {
          const double qx = sp.outer_x[k], qy = sp.outer_y[k];
          const double gx = qx < x_lo ? x_lo - qx : (qx > x_hi ? qx - x_hi : 0.0);
          const double gy = qy < y_lo ? y_lo - qy : (qy > y_hi ? qy - y_hi : 0.0);
          const double limit = sp.outer_r[k] + reach + rounding_margin<T>(qx, qy);
          if (gx * gx + gy * gy > limit * limit) {
            if (counters != nullptr) ++counters->screen_outer_skipped;
            continue;
          }
        }
        if (counters != nullptr) ++counters->screen_outer_tests;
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

/// The screen's walk over the points of one vector of lanes with GroupNear's lists: a pose is built only where a
/// listed disk can change a verdict (the pose before an interval is rebuilt when that interval needs it).
template <class L>
struct ScreenWalk {
  using T = lane_value_t<L>;
  static constexpr std::size_t kNone = ~std::size_t{0};
  ScreenAccumulator<L>& screen;
  const GroupShape& shape;
  const GroupTable<T>& tab;
  NearLists near;
  L last_d, last_du;
  bool last_parallel = false;
  std::size_t last_i = kNone;       ///< the point whose lateral state last_* hold
  std::size_t prev_pose_i = kNone;  ///< the point whose pose screen.prev holds

  FASTFRENET_HD bool outer_listed(std::size_t iv) const { return near.outer_begin[iv] != near.outer_begin[iv + 1]; }
  /// The points whose state a test needs: inner disks at i, outer disks of the interval ending at i, or of the one
  /// starting at i (its pose is that interval's first).
  FASTFRENET_HD bool wanted(std::size_t i, std::size_t n) const {
    if (near.inner_begin[i] != near.inner_begin[i + 1]) return true;
    const std::size_t intervals = screen.sp.intervals;
    if (i > 0 && outer_listed(i - 1)) return true;
    if (i < intervals && (i + 1 < n || intervals == screen.sp.steps) && outer_listed(i)) return true;
    return false;
  }

  FASTFRENET_HD FASTFRENET_INLINE void operator()(std::size_t i, L d, L du, L, bool parallel) {
    if (screen.all_hit) return;
    const std::uint32_t *k0 = near.inner + near.inner_begin[i], *k1 = near.inner + near.inner_begin[i + 1];
    const bool has_interval = i > 0 || screen.sp.intervals == screen.sp.steps;
    const std::size_t iv = i > 0 ? i - 1 : 0;
    const std::uint32_t *q0 = near.outer + near.outer_begin[iv], *q1 = near.outer + near.outer_begin[iv + 1];
    const bool outer_work = has_interval && q0 != q1 && screen.outer_needed();
    if (k0 == k1 && !outer_work) {  // nothing here can change a verdict: remember the lateral state only
      last_d = d, last_du = du, last_parallel = parallel, last_i = i;
      return;
    }
    // The interval's first pose (wanted() visited that point).
    if (outer_work && i > 0 && prev_pose_i != i - 1) screen.prev = pose_at<L>(shape, tab, i - 1, last_d, last_du, last_parallel);
    screen.add(i, pose_at<L>(shape, tab, i, d, du, parallel), k0, k1, q0, outer_work ? q1 : q0);
    last_d = d, last_du = du, last_parallel = parallel, last_i = i, prev_pose_i = i;
  }
};

/// The obstacle terms (and, with ob.screen, the collision screen) of one vector of lanes. With `near` (GroupNear)
/// only the obstacles and inner disks that can matter at a point are tested, and the pose is not rebuilt where
/// nothing can: the results are the same as without.
template <class L>
FASTFRENET_HD inline void obstacle_lanes(const BatchPointers& b, const GroupShape& shape, const GroupTable<lane_value_t<L>>& tab,
                           const EvaluationSettings& st, const ObstaclePointers& ob,
                           const ObstaclePoint<lane_value_t<L>>* points, std::size_t base, std::size_t lateral,
                           const NearLists& near = {}) {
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
  if (ob.screen != nullptr) {
    if (near.inner != nullptr) {
      ScreenWalk<L> walk{screen, shape, tab, near, zero, zero};
      visit_points_where<L>(b, shape, *tab.lateral, n, lateral, lat, walk,
                            [&](std::size_t i) { return !screen.all_hit && walk.wanted(i, n); });
    } else {
      auto screen_point = [&](std::size_t i, L d, L du, L, bool parallel) FASTFRENET_INLINE {
        if (!screen.all_hit) screen.add(i, pose_at<L>(shape, tab, i, d, du, parallel));
      };
      visit_points<L>(b, shape, *tab.lateral, n, lateral, lat, screen_point);
    }
    stopped = screen.all_hit;
    if (stopped && ob.counters != nullptr) ++ob.counters->vectors_proven_colliding;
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
    visit_points_where<L>(b, shape, *tab.lateral, n, lateral, lat, point, [&](std::size_t i) {
      return every_obstacle || near.obstacle_begin[i] != near.obstacle_begin[i + 1];
    });
    flush();
  }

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
/// group is filled on its first such vector, then `table_ready(shape, tab, g)` runs) and `skipped(base)` for the others.
template <class L, class Lanes, class Skipped, class TableReady>
inline void for_feasible_vectors(const BatchPointers& b, const ReferencePathView& path, const EvaluationSettings& st,
                                 bool skip_infeasible, std::size_t g0, std::size_t g1, Lanes&& lanes,
                                 Skipped&& skipped, TableReady&& table_ready) {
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
        table_ready(shape, tab, g);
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
  OwnerBoxes local;  // once per call when the caller gives them (evaluate_obstacle_costs does)
  if (ob.boxes == nullptr) local.build(&ob, ob.screen);
  const OwnerBoxes& boxes = ob.boxes != nullptr ? *ob.boxes : local;
  GroupNear<T> near;
  LateralBoundsCache bounds;
  near.reserve(st.grid.points, &ob, ob.screen);
  const NearLists lists = near.view(true, ob.screen != nullptr);
  for_feasible_vectors<L>(
      b, path, st, ob.skip_infeasible, g0, g1,
      [&](const GroupShape& shape, const GroupTable<T>& tab, std::size_t base, std::size_t lateral) {
        if (ob.counters != nullptr) ++ob.counters->vectors;
        obstacle_lanes<L>(b, shape, tab, st, ob, points.data(), base, lateral, lists);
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
        const LateralBoundsCache::Bounds& lb = bounds.get<L>(b, shape, tab, g, st.grid.points);
        near.build(tab, st.grid.points, &ob, ob.screen, boxes, lb.d_max, lb.step_max);
      });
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
        visit_points_where<L>(b, shape, *tab.lateral, st.grid.points, lateral, lat, walk,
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
