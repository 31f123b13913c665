#pragma once
/// \file
/// What an obstacle-stage group of trajectories can meet (lane-generic, host side of the lists): the ego pose at a
/// point, the lists of the obstacles and screen disks that can matter at each point of a group (GroupNear), and the
/// lateral bounds of a group's lanes they rest on. docs/architecture.md says why the lists are exact.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "fastfrenet/kernels/batch_pointers.hpp"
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
  const L d_s = parallel ? zero : (shape.arc_mode ? du : du * broadcast<L>(tab.point[i].inv_s_dot));
  const L one_krd = fmadd(-broadcast<L>(tab.point[i].kappa_r), d, one);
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
  const std::uint8_t* inner_sweeps = nullptr;  ///< per point: some listed inner disk has an inner_prev (a sweep test)
  const std::uint32_t *outer_begin = nullptr, *outer = nullptr;  ///< per interval: the outer disks to test
};

/// Which of GroupNear's lists build() makes (a stage builds a group's lists as its vectors need them).
inline constexpr unsigned kObstacleLists = 1, kInnerLists = 2, kOuterLists = 4, kAllLists = 7;

template <class T>
struct GroupNear {
  std::vector<std::uint32_t> obstacle_begin, obstacle;  ///< per point i: [obstacle_begin[i], obstacle_begin[i + 1])
  std::vector<std::uint32_t> inner_begin, inner;        ///< per point i: indices of the screen's inner disks
  std::vector<std::uint8_t> inner_sweeps;               ///< per point i: a listed disk there has an inner_prev
  std::vector<std::uint32_t> outer_begin, outer;        ///< per interval: indices of the screen's outer disks
  std::vector<std::uint32_t> near_owner;                ///< scratch: the owners near the group in a chunk
  std::vector<std::uint32_t> candidate;                 ///< scratch: the owners near the group's whole corridor
  std::vector<OwnerBoxes::Box> corridor;                ///< scratch: the group's corridor box per chunk
  std::vector<double> margin, dc_bound;                 ///< scratch: per point, per interval

  void reserve(std::size_t points, const ObstaclePointers* ob, const ScreenPointers* sp) {
    obstacle_begin.assign(points + 1, 0), inner_begin.assign(points + 1, 0), inner_sweeps.assign(points, 0);
    if (ob != nullptr) obstacle.resize(points * ob->obstacles), near_owner.reserve(ob->obstacles), candidate.reserve(ob->obstacles);
    if (sp != nullptr) {
      inner.resize(sp->inner_begin[sp->steps]);
      outer_begin.assign(sp->intervals + 1, 0), outer.resize(sp->outer_begin[sp->intervals]);
      near_owner.reserve(std::max<std::size_t>(near_owner.capacity(), sp->owners));
      candidate.reserve(std::max<std::size_t>(candidate.capacity(), sp->owners));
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
             const OwnerBoxes& boxes, double d_max, double step_max, unsigned parts = kAllLists) {
    constexpr std::size_t C = OwnerBoxes::kChunk;
    const bool bounded = d_max < 1e300 && step_max < 1e300;  // false for NaN and inf
    // The corridor box of chunk c: points [c C, (c + 1) C] (the last one closes the chunk's last interval).
    const std::size_t chunks = OwnerBoxes::chunks_of(n);
    corridor.assign(chunks, OwnerBoxes::Box{});
    margin.resize(n);
    double slack = 0.0;
    for (std::size_t i = 0; i < n; ++i) margin[i] = rounding_margin<T>(tab.x_r[i], tab.y_r[i]), slack = std::max(slack, margin[i]);
    OwnerBoxes::Box whole;  // the corridor over the horizon
    for (std::size_t c = 0; c < chunks; ++c) {
      for (std::size_t i = c * C; i <= std::min((c + 1) * C, n - 1); ++i)
        corridor[c].add(tab.x_r[i], tab.y_r[i], bounded ? d_max : 0.0);
      whole.add(corridor[c]);
    }
    // The owners of a family whose whole-horizon box comes within `grow_max` (the largest grow of any chunk) of
    // the whole corridor: only they can be near in a chunk (boxes inside boxes that are apart are apart), so the
    // far ones cost one test per group, not one per chunk.
    auto near_in_horizon = [&](const std::vector<OwnerBoxes::Box>& whole_box, std::size_t owners, double grow_max) {
      candidate.clear();
      for (std::size_t o = 0; o < owners; ++o)
        if (!bounded || !whole_box[o].apart(whole.x_lo, whole.x_hi, whole.y_lo, whole.y_hi, grow_max + slack))
          candidate.push_back(static_cast<std::uint32_t>(o));
    };
    // The candidates whose chunk-c box comes within `grow` of the corridor there (every owner without finite
    // lateral bounds).
    auto near_in_chunk = [&](const std::vector<OwnerBoxes::Box>& box, std::size_t owner_chunks, std::size_t c,
                             double grow) {
      near_owner.clear();
      const OwnerBoxes::Box& g = corridor[std::min(c, chunks - 1)];
      for (const std::uint32_t o : candidate)
        if (!bounded || !box[o * owner_chunks + c].apart(g.x_lo, g.x_hi, g.y_lo, g.y_hi, grow + slack))
          near_owner.push_back(o);
    };

    if (ob != nullptr && (parts & kObstacleLists) != 0) {
      const double box_r = std::sqrt(ob->half_length * ob->half_length + ob->half_width * ob->half_width);
      std::uint32_t no = 0;
      near_in_horizon(boxes.obstacle_whole, ob->obstacles, box_r);
      for (std::size_t i = 0; i < n; ++i) {
        if (i % C == 0) near_in_chunk(boxes.obstacle, boxes.obstacle_chunks, i / C, box_r);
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
    if (sp == nullptr || (parts & (kInnerLists | kOuterLists)) == 0) return;
    const double hl = sp->half_length, hw = sp->half_width;
    const double box_r = std::sqrt(hl * hl + hw * hw), offset = 2.0 * hl / 3.0;
    const bool owned = boxes.screen_owned();
    // The bound on |dc| per interval (independent square roots: one pass).
    dc_bound.resize(sp->intervals);
    for (std::size_t iv = 0; iv < sp->intervals; ++iv) {
      const std::size_t i1 = n > 1 ? iv + 1 : 0, i0 = n > 1 ? iv : 0;
      const double dx = tab.x_r[i1] - tab.x_r[i0], dy = tab.y_r[i1] - tab.y_r[i0];
      const double dth = tab.theta_r[i1] - tab.theta_r[i0];
      dc_bound[iv] = std::sqrt(dx * dx + dy * dy) + step_max + d_max * (dth < 0 ? -dth : dth);
    }
    double dc_max = 0.0;
    for (std::size_t iv = 0; iv < sp->intervals; ++iv) dc_max = std::max(dc_max, dc_bound[iv]);
    // Inner disks. With inner_prev, a disk at step i >= 1 is also tested over the interval [i - 1, i], against the
    // ego's segment from its rear at i - 1 to its front at i grown by hw. Along the reference tangent at p_r(i)
    // (a, as above) that segment lies in [min(0, a_prev) - hl, max(0, a_prev) + hl], with a_prev the position of
    // c_{i-1}: that of p_r(i-1), give or take d_max |theta_r(i) - theta_r(i-1)|; the disk's segment grown by r lies
    // in [min(a(q_prev), a(q)) - r, max(...) + r]. Where the two ranges are apart, no lane can hit: the disk is kept
    // otherwise (the range of the step test, |a(q)| <= r + hl, lies inside). Per chunk, a hit needs the disk's
    // segment within hl + r + |dc| of the lane's centre c_i (the ego segment's ends lie within |dc| + hl - hw of
    // it), and the owner's chunk boxes hold those segments grown by r (OwnerBoxes).
    const bool sweeps = sp->inner_prev != nullptr && sp->intervals + 1 == sp->steps;
    std::uint32_t ni = 0;
    if (owned && (parts & kInnerLists) != 0) near_in_horizon(boxes.inner_whole, sp->owners, hl + (sweeps ? dc_max : 0.0));
    for (std::size_t i = 0; i < n && (parts & kInnerLists) != 0; ++i) {
      if (owned && i % C == 0) {
        double grow = hl;
        if (sweeps) {  // the intervals ending at the chunk's points
          double dc_chunk = 0.0;
          for (std::size_t j = i; j < std::min(i + C, n); ++j)
            if (j > 0) dc_chunk = std::max(dc_chunk, dc_bound[j - 1]);
          grow += dc_chunk;
        }
        near_in_chunk(boxes.inner, boxes.inner_chunks, i / C, grow);
      }
      inner_begin[i] = ni;
      inner_sweeps[i] = 0;
      if (owned && near_owner.empty()) continue;
      const double xr = tab.x_r[i], yr = tab.y_r[i], cr = tab.cos_r[i], sr = tab.sin_r[i];
      const double margin_i = margin[i];
      const bool sweep_here = sweeps && i > 0;
      double ego_lo = -hl, ego_hi = hl;  // the ego segment's range along the tangent (sweep_here)
      if (sweep_here) {
        const double a_prev = (tab.x_r[i - 1] - xr) * cr + (tab.y_r[i - 1] - yr) * sr;
        const double dth = tab.theta_r[i] - tab.theta_r[i - 1];
        const double slack = bounded ? d_max * (dth < 0 ? -dth : dth) : 1e308;
        ego_lo = std::min(0.0, a_prev - slack) - hl - margin_i, ego_hi = std::max(0.0, a_prev + slack) + hl + margin_i;
      }
      auto test = [&](std::uint32_t k) {
        const double along = (sp->inner_x[k] - xr) * cr + (sp->inner_y[k] - yr) * sr;
        const std::uint32_t q = sweep_here ? sp->inner_prev[k] : kNoPreviousDisk;
        if (q == kNoPreviousDisk) {
          if ((along < 0 ? -along : along) <= sp->inner_r[k] + hl + margin_i) inner[ni++] = k;
          return;
        }
        const double along_q = (sp->inner_x[q] - xr) * cr + (sp->inner_y[q] - yr) * sr;
        const double r = sp->inner_r[k];
        if (std::min(along, along_q) - r <= ego_hi && std::max(along, along_q) + r >= ego_lo) inner[ni++] = k, inner_sweeps[i] = 1;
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
    if ((parts & kInnerLists) != 0) inner_begin[n] = ni;
    if ((parts & kOuterLists) == 0) return;
    // Outer disks.
    std::uint32_t nq = 0;
    if (owned) near_in_horizon(boxes.outer_whole, sp->owners, box_r + dc_max + offset);
    for (std::size_t iv = 0; iv < sp->intervals; ++iv) {
      if (owned && iv % C == 0) {
        double dc_chunk = 0.0;
        for (std::size_t j = iv; j < std::min(iv + C, sp->intervals); ++j) dc_chunk = std::max(dc_chunk, dc_bound[j]);
        near_in_chunk(boxes.outer, boxes.outer_chunks, iv / C, box_r + dc_chunk + offset);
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
      v.inner_begin = inner_begin.data(), v.inner = inner.data(), v.inner_sweeps = inner_sweeps.data();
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
    visit_points<L>(shape, *tab.lateral, n, lat, point);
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

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET
