#pragma once
/// \file
/// The collision screen of one vector of lanes (lane-generic): certain hits and certain misses from disks
/// (ScreenAccumulator), and its walk over a group's listed points (ScreenWalk).

#include <cmath>
#include <cstdint>

#include "fastfrenet/kernels/batch_pointers.hpp"
#include "fastfrenet/kernels/obstacle_near.hpp"

namespace fastfrenet::kernels::FASTFRENET_TARGET {

/// Squared distance between the segment from (px, py) to (px + dx, py + dy) (per lane; inv_d2 = 1 / |d|^2, or 0 for
/// a point) and the one from (ax, ay) to (ax + ex, ay + ey) (the same in every lane; inv_e2 likewise): 0 where they
/// cross, else the least of the four endpoint-to-segment distances.
template <class L>
FASTFRENET_HD FASTFRENET_INLINE inline L segment_distance2(L px, L py, L dx, L dy, L inv_d2, L ax, L ay, L ex, L ey, L inv_e2) {
  using T = lane_value_t<L>;
  const L zero = broadcast<L>(T(0)), one = broadcast<L>(T(1));
  const auto to_segment = [&](L qx, L qy, L ox, L oy, L ux, L uy, L inv_u2) FASTFRENET_INLINE {
    const L rx = qx - ox, ry = qy - oy;
    const L t = min(max(fmadd(rx, ux, ry * uy) * inv_u2, zero), one);
    const L wx = fmadd(-t, ux, rx), wy = fmadd(-t, uy, ry);
    return fmadd(wx, wx, wy * wy);
  };
  const L qx = px + dx, qy = py + dy, bx = ax + ex, by = ay + ey;
  const L d2 = min(min(to_segment(px, py, ax, ay, ex, ey, inv_e2), to_segment(qx, qy, ax, ay, ex, ey, inv_e2)),
                   min(to_segment(ax, ay, px, py, dx, dy, inv_d2), to_segment(bx, by, px, py, dx, dy, inv_d2)));
  // A proper crossing: each segment's ends strictly on both sides of the other's line (touching and collinear
  // overlaps have an endpoint at distance 0 above).
  const L c1 = fmadd(ex, py - ay, -ey * (px - ax)), c2 = fmadd(ex, qy - ay, -ey * (qx - ax));
  const L c3 = fmadd(dx, ay - py, -dy * (ax - px)), c4 = fmadd(dx, by - py, -dy * (bx - px));
  return select((c1 * c2 < zero) && (c3 * c4 < zero), zero, d2);
}

/// The collision screen of one vector of lanes (obstacles.hpp, screen_collisions). The ego box (half sizes
/// hl >= hw) holds a capsule of radius hw along its heading (three disks of radius hw at 0, +-(hl - hw) and what lies
/// between them) and lies in three outer disks of radius hypot(hl / 3, hw) at 0, +-2 hl / 3. Its sweep over an
/// interval [i - 1, i] (the hull of the two boxes) holds the capsule of radius hw from the rear end of the capsule's
/// axis at i - 1 to the front end at i.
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
  bool hits_only = false;  ///< the hit tests only (no outer disks: no lane is found near)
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
    const bool outer = !hits_only && outer_needed();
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
    // Certain overlap in the interval [i - 1, i] (prev holds the pose at i - 1), where a lane is left that the steps
    // did not prove colliding: the ego's axis segment from its rear at i - 1 to its front at i, grown by hw, against
    // a disk's two centres (inner_prev) grown by the smaller radius: both capsules lie in the hulls the exact check
    // intersects (CollisionScreenDisks::inner_prev).
    if (i > 0 && sp.inner_prev != nullptr && sp.intervals + 1 == sp.steps && k0 != k1 && !all_lanes<L>(hit > zero))
      add_sweeps(p, inner, k0, k1);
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

  /// The sweep tests of add() for the inner disks k0 .. k1 (of the list `inner`, or all of step i).
  FASTFRENET_HD FASTFRENET_INLINE void add_sweeps(const Pose<L>& p, const std::uint32_t* inner, std::uint32_t k0,
                                                  std::uint32_t k1) {
    const L rear_x = fmadd(-inner_off, prev.c, prev.x), rear_y = fmadd(-inner_off, prev.s, prev.y);
    const L axis_x = fmadd(inner_off, p.c, p.x) - rear_x, axis_y = fmadd(inner_off, p.s, p.y) - rear_y;
    const L axis2 = fmadd(axis_x, axis_x, axis_y * axis_y);
    const L inv_axis2 = select(axis2 > zero, one / select(axis2 > zero, axis2, one), zero);
    const L mid_x = fmadd(half, axis_x, rear_x), mid_y = fmadd(half, axis_y, rear_y), half_axis = half * sqrt_lanes(axis2);
    for (std::uint32_t kk = k0; kk < k1 && !all_lanes<L>(hit > zero); ++kk) {
      const std::uint32_t k = inner != nullptr ? inner[kk] : kk;
      const std::uint32_t q = sp.inner_prev[k];
      if (q == kNoPreviousDisk) continue;
      const double rq = sp.inner_r[q] < sp.inner_r[k] ? sp.inner_r[q] : sp.inner_r[k];
      const double reach = sp.half_width + rq - rounding_margin<T>(sp.inner_x[k], sp.inner_y[k]);
      if (!(reach > 0.0)) continue;
      const double ex = sp.inner_x[k] - sp.inner_x[q], ey = sp.inner_y[k] - sp.inner_y[q], e2 = ex * ex + ey * ey;
      // Coarse first: the segments' midpoints farther apart than the reach plus both half lengths in every lane.
      const L gx = broadcast<L>(static_cast<T>(sp.inner_x[q] + 0.5 * ex)) - mid_x;
      const L gy = broadcast<L>(static_cast<T>(sp.inner_y[q] + 0.5 * ey)) - mid_y;
      const L coarse = half_axis + broadcast<L>(static_cast<T>(reach + 0.5 * std::sqrt(e2) + 0.01));
      if (!any_lane<L>(fmadd(gx, gx, gy * gy) <= coarse * coarse)) continue;
      const L d2 = segment_distance2<L>(rear_x, rear_y, axis_x, axis_y, inv_axis2,
                                        broadcast<L>(static_cast<T>(sp.inner_x[q])), broadcast<L>(static_cast<T>(sp.inner_y[q])),
                                        broadcast<L>(static_cast<T>(ex)), broadcast<L>(static_cast<T>(ey)),
                                        broadcast<L>(static_cast<T>(e2 > 0.0 ? 1.0 / e2 : 0.0)));
      const L reach_l = broadcast<L>(static_cast<T>(reach));
      hit = select(d2 <= reach_l * reach_l, one, hit);
    }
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
  FASTFRENET_HD bool inner_listed(std::size_t i) const { return near.inner_begin[i] != near.inner_begin[i + 1]; }
  FASTFRENET_HD bool wanted(std::size_t i, std::size_t n) const {
    if (inner_listed(i)) return true;
    // The pose before an interval whose inner disks are tested over the sweep.
    if (near.inner_sweeps != nullptr && i + 1 < n && near.inner_sweeps[i + 1]) return true;
    if (screen.hits_only) return false;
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
    const bool outer_work = !screen.hits_only && has_interval && q0 != q1 && screen.outer_needed();
    if (k0 == k1 && !outer_work) {  // nothing here can change a verdict: remember the lateral state only
      last_d = d, last_du = du, last_parallel = parallel, last_i = i;
      return;
    }
    // The interval's first pose (wanted() visited that point).
    const bool sweep_work = near.inner_sweeps != nullptr && near.inner_sweeps[i] && !all_lanes<L>(screen.hit > screen.zero);
    if ((outer_work || sweep_work) && i > 0 && prev_pose_i != i - 1)
      screen.prev = pose_at<L>(shape, tab, i - 1, last_d, last_du, last_parallel);
    screen.add(i, pose_at<L>(shape, tab, i, d, du, parallel), k0, k1, q0, outer_work ? q1 : q0);
    last_d = d, last_du = du, last_parallel = parallel, last_i = i, prev_pose_i = i;
  }
};

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET
