#pragma once
/// \file
/// The fused kernel over one group of a TrajectoryBatch: lateral polynomials, Werling transform, feasibility checks
/// and cost terms for every lane (lateral variant) and every point, without per-point storage.
///
/// Work split (docs/architecture.md): everything that depends only on the group is computed once per point in
/// double and broadcast: the longitudinal profile s(t), the reference path at s(t), and the lateral polynomial's
/// part that comes from the shared initial state (c0 + c1 u + c2 u^2) together with the powers of u. Lanes run
/// across the lateral variants and carry only c3..c5, so the lane loop has no gathers and few live registers.
/// Violations are running minima of the violating point index, costs per-lane accumulators; only per-trajectory
/// values are written.

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "fastfrenet/kernels/batch_pointers.hpp"
#include "fastfrenet/kernels/costs.hpp"
#include "fastfrenet/kernels/feasibility.hpp"
#include "fastfrenet/kernels/frenet_to_cartesian.hpp"
#include "fastfrenet/kernels/lanes.hpp"
#include "fastfrenet/kernels/path_lookup.hpp"
#include "fastfrenet/kernels/polynomial.hpp"
#include "fastfrenet/kernels/twin_lanes.hpp"

namespace fastfrenet::kernels::FASTFRENET_TARGET {

/// The lateral polynomial at each point, split as d(u) = base(u) + c3 u^3 + c4 u^4 + c5 u^5 (and its first two
/// derivatives in u): base = c0 + c1 u + c2 u^2 comes from the initial state, which every trajectory of a batch
/// shares, so only c3..c5 vary per lane. In time mode (u = t) it depends on nothing but the time grid and is
/// built once per call; in arc-length mode (u = s - s0) once per group.
template <class T>
struct LateralBasis {
  alignas(64) T base[kMaxPoints], base_u[kMaxPoints], base_uu[kMaxPoints];
  alignas(64) T p3[kMaxPoints], p4[kMaxPoints], p5[kMaxPoints];  // u^3, u^4, u^5
  alignas(64) T q3[kMaxPoints], q4[kMaxPoints], q5[kMaxPoints];  // 3u^2, 4u^3, 5u^4
  alignas(64) T r3[kMaxPoints], r4[kMaxPoints], r5[kMaxPoints];  // 6u, 12u^2, 20u^3

  FASTFRENET_HD void set(std::size_t i, double u, double c0, double c1, double c2) {
    const double u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u;
    base[i] = static_cast<T>(c0 + u * (c1 + u * c2));
    base_u[i] = static_cast<T>(c1 + 2.0 * c2 * u);
    base_uu[i] = static_cast<T>(2.0 * c2);
    p3[i] = static_cast<T>(u3), p4[i] = static_cast<T>(u4), p5[i] = static_cast<T>(u5);
    q3[i] = static_cast<T>(3.0 * u2), q4[i] = static_cast<T>(4.0 * u3), q5[i] = static_cast<T>(5.0 * u4);
    r3[i] = static_cast<T>(6.0 * u), r4[i] = static_cast<T>(12.0 * u2), r5[i] = static_cast<T>(20.0 * u3);
  }
};

/// One point's values shared by all lanes of a group: the longitudinal profile and the reference path there.
/// One record per point (not a column per value): the table's fill writes a point with one or two vector stores
/// instead of seven scalar ones, and the lanes read it with broadcasts from one cache line.
template <class T>
struct alignas(8 * sizeof(T)) TablePoint {
  T s_dot, s_ddot, inv_s_dot, inv_s_dot2, kappa_r, dkappa_r;
  T index;   ///< the point index i as a lane value (for first-violation tracking)
  T unused;  ///< pads the record to 8 values
};

/// Per-point values shared by all lanes of a group (computed in double, stored in the lane precision).
template <class T>
struct GroupTable {
  TablePoint<T> point[kMaxPoints];  ///< longitudinal profile and reference path
  const LateralBasis<T>* lateral;   ///< the time basis, or arc_basis
  LateralBasis<T> arc_basis;        ///< arc-length mode only
  // Only with a PointSink:
  alignas(64) double s[kMaxPoints];
  alignas(64) double x_r[kMaxPoints];
  alignas(64) double y_r[kMaxPoints];
  alignas(64) double theta_r[kMaxPoints];
  alignas(64) double cos_r[kMaxPoints];
  alignas(64) double sin_r[kMaxPoints];
};

/// The time-mode basis for the batch's shared initial lateral state (slot 0's c0..c2).
template <class T>
inline void fill_time_basis(const BatchPointers& b, const EvaluationSettings& st, LateralBasis<T>& basis) {
  for (std::size_t i = 0; i < st.grid.points; ++i)
    basis.set(i, static_cast<double>(i) * st.grid.dt, b.lat_initial[0], b.lat_initial[1], b.lat_initial[2]);
}

/// Group scalars derived while filling the table.
struct GroupShape {
  std::size_t n_poly;      ///< points [0, n_poly) are on the polynomials (t < t1)
  bool exact_end;          ///< point n_poly lies on t1: it takes the exact end state
  std::size_t check_last;  ///< last point the kinematic checks look at
  std::size_t path_bad;    ///< first point whose s is off the reference path (points if none)
  bool arc_mode;
  double u1;
  double lon_jerk;  ///< integral of the squared longitudinal jerk over [0, t1]
};

/// The group's scalars: where t1 falls on the grid, the checked range, the longitudinal jerk (path_bad = points:
/// fill_group_point reports the points off the path).
FASTFRENET_HD inline GroupShape group_shape(const BatchPointers& b, std::size_t g, const EvaluationSettings& st) {
  const std::size_t n = st.grid.points;
  const double dt = st.grid.dt;
  const double t1 = b.group_t1[g];
  Coefficients<double> lon;
  for (int k = 0; k < 6; ++k) lon[k] = b.group_lon[k][g];
  GroupShape shape{};
  shape.arc_mode = b.group_mode[g] == static_cast<std::uint8_t>(soa::LateralMode::arc_length);
  shape.u1 = b.group_u1[g];
  shape.path_bad = n;
  shape.n_poly = n;
  shape.exact_end = false;
  // The scan starts one step below t1's grid position (no earlier point can reach t1 - kTimeEps), so a group
  // costs a few comparisons, not one per point; NaN or negative t1 scans from 0.
  const double below = (t1 - kTimeEps) / dt - 1.0;
  const std::size_t first = below > 0.0 ? (below < static_cast<double>(n) ? static_cast<std::size_t>(below) : n) : 0;
  for (std::size_t i = first; i < n; ++i) {
    if (static_cast<double>(i) * dt >= t1 - kTimeEps) {
      shape.n_poly = i;
      const double off = static_cast<double>(i) * dt - t1;
      shape.exact_end = (off < 0.0 ? -off : off) <= kTimeEps;
      break;
    }
  }
  const std::size_t last_on_poly = shape.exact_end ? shape.n_poly : shape.n_poly - 1;
  shape.check_last = st.check_whole_horizon ? n - 1 : (last_on_poly < n ? last_on_poly : n - 1);
  shape.lon_jerk = squared_jerk_integral(lon, t1);
  return shape;
}

/// s, s', s'' of group g at point i: the polynomial before t1, the exact end state at t1, constant speed after.
struct LongitudinalPoint {
  double s, sd, sdd;
};

FASTFRENET_HD inline Coefficients<double> longitudinal_coefficients(const BatchPointers& b, std::size_t g) {
  Coefficients<double> lon;
  for (int k = 0; k < 6; ++k) lon[k] = b.group_lon[k][g];
  return lon;
}

/// The extension to the horizon after t1: constant speed along the road.
FASTFRENET_HD inline LongitudinalPoint longitudinal_extension(const BatchPointers& b, std::size_t g, double t) {
  const double v1 = b.group_v1[g];
  return {b.group_s1[g] + v1 * (t - b.group_t1[g]), v1, 0.0};
}

FASTFRENET_HD inline LongitudinalPoint longitudinal_point(const BatchPointers& b, std::size_t g,
                                                          const EvaluationSettings& st, const GroupShape& shape,
                                                          std::size_t i) {
  const double t = static_cast<double>(i) * st.grid.dt;
  if (i < shape.n_poly) {
    const PolyValue<double> p = evaluate_polynomial(longitudinal_coefficients(b, g), t);
    return {p.p, p.dp, p.ddp};
  }
  if (i == shape.n_poly && shape.exact_end) return {b.group_s1[g], b.group_v1[g], b.group_a1[g]};
  return longitudinal_extension(b, g, t);
}

/// longitudinal_point for every point, as columns: branch-free loops over the polynomial's points and the
/// extension's (the compiler vectorises them), the same values as longitudinal_point.
inline void longitudinal_points(const BatchPointers& b, std::size_t g, const EvaluationSettings& st,
                                const GroupShape& shape, double* s, double* sd, double* sdd) {
  const std::size_t n = st.grid.points, n_poly = shape.n_poly < n ? shape.n_poly : n;
  const double dt = st.grid.dt;
  const Coefficients<double> lon = longitudinal_coefficients(b, g);
  // A 32-bit counter: AVX2 converts 32-bit integers to double, not 64-bit ones (n <= kMaxPoints).
  for (int i = 0; i < static_cast<int>(n_poly); ++i) {
    const PolyValue<double> p = evaluate_polynomial(lon, static_cast<double>(i) * dt);
    s[i] = p.p, sd[i] = p.dp, sdd[i] = p.ddp;
  }
  std::size_t i = n_poly;
  if (shape.exact_end && i < n) s[i] = b.group_s1[g], sd[i] = b.group_v1[g], sdd[i] = b.group_a1[g], ++i;
  for (; i < n; ++i) {
    const LongitudinalPoint e = longitudinal_extension(b, g, static_cast<double>(i) * dt);
    s[i] = e.s, sd[i] = e.sd, sdd[i] = e.sdd;
  }
}

/// 1 / s_dot for the arc-length derivatives d_s = d_dot / s_dot, d_ss; 0 below kMinSpeedForArcDerivatives (the
/// frame is stationary there). The division is unconditional on a safe value, so a loop of these vectorises.
FASTFRENET_HD inline double inverse_speed(double sd) {
  const bool moving = sd > kMinSpeedForArcDerivatives;
  const double inv = 1.0 / (moving ? sd : 1.0);
  return moving ? inv : 0.0;
}

/// Point i of group g's table from its longitudinal state (inv_sd: inverse_speed(lon.sd)): the profile, the
/// reference path there, the arc-length basis in arc mode. Returns false when s(t_i) is off the reference path.
template <class T>
FASTFRENET_HD inline bool fill_table_point(const BatchPointers& b, const ReferencePathView& path, bool with_pose,
                                           const GroupShape& shape, std::size_t i, const LongitudinalPoint& lon,
                                           double inv_sd, GroupTable<T>& tab) {
  const double s = lon.s, sd = lon.sd;
  const ReferenceSample ref = sample_reference(path, s, with_pose);
  tab.point[i] = {static_cast<T>(sd),           static_cast<T>(lon.sdd),   static_cast<T>(inv_sd),
                  static_cast<T>(inv_sd * inv_sd), static_cast<T>(ref.kappa), static_cast<T>(ref.dkappa),
                  static_cast<T>(i),            T(0)};
  if (shape.arc_mode) {  // every point: d(u) is a function of arc length, held at u1 (d1, 0, 0) beyond it
    const double u = s - b.s0;
    tab.arc_basis.set(i, u < 0.0 ? 0.0 : (u > shape.u1 ? shape.u1 : u), b.lat_initial_arc[0], b.lat_initial_arc[1],
                      b.lat_initial_arc[2]);
  }
  if (with_pose) {
    tab.s[i] = s;
    tab.x_r[i] = ref.x;
    tab.y_r[i] = ref.y;
    tab.theta_r[i] = ref.theta;
    tab.cos_r[i] = ref.cos_theta;
    tab.sin_r[i] = ref.sin_theta;
  }
  return ref.in_range;
}

/// Point i of group g's table (one GPU thread's share). Returns false when s(t_i) is off the reference path.
template <class T>
FASTFRENET_HD inline bool fill_group_point(const BatchPointers& b, std::size_t g, const ReferencePathView& path,
                                           const EvaluationSettings& st, bool with_pose, const GroupShape& shape,
                                           std::size_t i, GroupTable<T>& tab) {
  const LongitudinalPoint lon = longitudinal_point(b, g, st, shape, i);
  return fill_table_point(b, path, with_pose, shape, i, lon, inverse_speed(lon.sd), tab);
}

/// Group g's table (fill_group_point for every point) in passes: the longitudinal states and 1 / s_dot in loops
/// the compiler vectorises, then the reference lookups point by point (a short chain per point, so the CPU overlaps
/// several; one pass was bound by the latency of polynomial -> segment -> curvature). Vectorising the lookups too
/// (a vector of points at a time, segments gathered or copied, or a vectorised pass of segment positions) was
/// measured no faster on the AVX2 development machine.
template <class T>
inline GroupShape fill_group_table(const BatchPointers& b, std::size_t g, const ReferencePathView& path,
                                   const EvaluationSettings& st, bool with_pose, const LateralBasis<T>& time_basis,
                                   GroupTable<T>& tab) {
  GroupShape shape = group_shape(b, g, st);
  tab.lateral = shape.arc_mode ? &tab.arc_basis : &time_basis;
  alignas(64) double s[kMaxPoints], sd[kMaxPoints], sdd[kMaxPoints];
  longitudinal_points(b, g, st, shape, s, sd, sdd);
  alignas(64) double inv_sd[kMaxPoints];
  for (int i = 0; i < static_cast<int>(st.grid.points); ++i) inv_sd[i] = inverse_speed(sd[i]);  // vectorised
  // with_pose as a constant: without poses the reference sample's pose fields are dropped, not kept on the stack.
  const auto fill = [&](auto pose) {
    for (std::size_t i = 0; i < st.grid.points; ++i)
      if (!fill_table_point(b, path, decltype(pose)::value, shape, i, {s[i], sd[i], sdd[i]}, inv_sd[i], tab) &&
          shape.path_bad == st.grid.points)
        shape.path_bad = i;
  };
  if (with_pose) fill(std::true_type{});
  else fill(std::false_type{});
  return shape;
}

/// Writes the lanes of `v` that the sink wants into PointStates.
template <class L>
inline void sink_lanes(const PointSink& sink, const std::int32_t* rows, soa::PointQuantity q, std::size_t i, L v) {
  using T = lane_value_t<L>;
  if (!(sink.quantities >> static_cast<unsigned>(q) & 1u)) return;
  alignas(64) T tmp[lane_width<L>];
  store(v, tmp);
  for (std::size_t j = 0; j < lane_width<L>; ++j) {
    const std::int32_t row = rows[j];
    if (row >= 0) sink.states->value(q, static_cast<std::size_t>(row), i) = static_cast<double>(tmp[j]);
  }
}

template <class L>
inline bool sink_wants(const PointSink* sink, std::size_t base) {
  if (sink == nullptr) return false;
  for (std::size_t j = 0; j < lane_width<L>; ++j)
    if (sink->row(base + j) >= 0) return true;
  return false;
}

/// Keeps every per-point quantity of one vector of lanes at point i (the slow path of evaluate_states).
template <class L>
inline void sink_point(const PointSink& sink, const std::int32_t* rows, const GroupTable<lane_value_t<L>>& tab,
                       std::size_t i, double dt, L d, L d_s, L d_t, L d_tt, const CartesianMotion<L>& m,
                       L prev_kappa) {
  using T = lane_value_t<L>;
  using Q = soa::PointQuantity;
  const L sin_r = broadcast<L>(static_cast<T>(tab.sin_r[i])), cos_r = broadcast<L>(static_cast<T>(tab.cos_r[i]));
  sink_lanes(sink, rows, Q::s, i, broadcast<L>(static_cast<T>(tab.s[i])));
  sink_lanes(sink, rows, Q::s_dot, i, broadcast<L>(tab.point[i].s_dot));
  sink_lanes(sink, rows, Q::s_ddot, i, broadcast<L>(tab.point[i].s_ddot));
  sink_lanes(sink, rows, Q::d, i, d);
  sink_lanes(sink, rows, Q::d_dot, i, d_t);
  sink_lanes(sink, rows, Q::d_ddot, i, d_tt);
  sink_lanes(sink, rows, Q::x, i, fmadd(-d, sin_r, broadcast<L>(static_cast<T>(tab.x_r[i]))));
  sink_lanes(sink, rows, Q::y, i, fmadd(d, cos_r, broadcast<L>(static_cast<T>(tab.y_r[i]))));
  sink_lanes(sink, rows, Q::heading, i, atan2(d_s, m.one_krd) + broadcast<L>(static_cast<T>(tab.theta_r[i])));
  sink_lanes(sink, rows, Q::curvature, i, m.kappa);
  // Curvature rate: backward difference (point 0 gets point 1's value after the loop).
  sink_lanes(sink, rows, Q::curvature_rate, i, (m.kappa - prev_kappa) * broadcast<L>(static_cast<T>(1.0 / dt)));
  sink_lanes(sink, rows, Q::velocity, i, m.v);
  sink_lanes(sink, rows, Q::acceleration, i, m.a);
  sink_lanes(sink, rows, Q::yaw_rate, i, m.v * m.kappa);
}

/// The lane-specific part of one vector of lanes' lateral polynomials: c3..c5 and the end state d(u1), d'(u1),
/// d''(u1).
template <class L>
struct LateralLanes {
  L c3, c4, c5, end_d, end_du, end_duu;
};

template <class L>
FASTFRENET_HD FASTFRENET_INLINE inline LateralLanes<L> load_lateral(const BatchPointers& b, std::size_t lateral) {
  return {load_from_double<L>(b.lat[0] + lateral),  load_from_double<L>(b.lat[1] + lateral),
          load_from_double<L>(b.lat[2] + lateral),  load_from_double<L>(b.lat_d1 + lateral),
          load_from_double<L>(b.lat_d1_u + lateral), load_from_double<L>(b.lat_d1_uu + lateral)};
}

/// A vector whose lanes are split into K equal parts, each one group's (K = 2 or 4 groups of at most W / K
/// trajectories each, with the same t1 and all in time mode: they share the grid shape and the time basis and
/// differ only in the longitudinal profile). Small batches (level 0: groups of 4 trajectories) then need a half or
/// a quarter of the vectors. Part k: group `tab[k]`'s table, shape, first slot and first lateral slot.
template <class L>
struct PackedGroups {
  static constexpr std::size_t kMax = 4;
  const GroupTable<lane_value_t<L>>* tab[kMax];
  const GroupShape* shape[kMax];
  std::size_t base[kMax], lateral[kMax];
};

/// Lanes [k W / K, (k + 1) W / K) from column + start[k].
template <class L, std::size_t K>
FASTFRENET_HD FASTFRENET_INLINE inline L load_parts(const double* column, const std::size_t* start) {
  using T = lane_value_t<L>;
  constexpr std::size_t W = lane_width<L>, P = W / K;
  alignas(64) T tmp[W];
  for (std::size_t k = 0; k < K; ++k)
    for (std::size_t j = 0; j < P; ++j) tmp[k * P + j] = static_cast<T>(column[start[k] + j]);
  return load<L>(tmp);
}

template <class L, std::size_t K>
FASTFRENET_HD FASTFRENET_INLINE inline LateralLanes<L> load_lateral_parts(const BatchPointers& b, const std::size_t* start) {
  return {load_parts<L, K>(b.lat[0], start),   load_parts<L, K>(b.lat[1], start),
          load_parts<L, K>(b.lat[2], start),   load_parts<L, K>(b.lat_d1, start),
          load_parts<L, K>(b.lat_d1_u, start), load_parts<L, K>(b.lat_d1_uu, start)};
}

/// Whether groups g and h can share a vector of W lanes as two halves (PackedGroups).
inline bool can_pair(const BatchPointers& b, std::size_t g, std::size_t h, std::size_t W) {
  const auto time_mode = static_cast<std::uint8_t>(soa::LateralMode::time);
  return W >= 2 && b.group_count[g] <= W / 2 && b.group_count[h] <= W / 2 && b.group_t1[g] == b.group_t1[h] &&
         b.group_u1[g] == b.group_u1[h] && b.group_mode[g] == time_mode && b.group_mode[h] == time_mode;
}

/// Calls point(i, d, du, duu, parallel) for the points 0..n-1 of one vector of lanes: the lateral polynomial
/// d(u) = base(u) + c3 u^3 + c4 u^4 + c5 u^5 and its u-derivatives before t1, the exact end state at t1 (when t1 is
/// a grid point), and the extension to the horizon (d held, derivatives 0, parallel = true). In arc-length mode the
/// polynomial covers every point (u clamped to [0, u1], where it equals the end state): u1 may exceed the arc
/// length the trajectory covers (a lateral move from standstill spread over a minimum distance). Every stage that
/// walks a trajectory's points goes through here, so they cannot disagree about where it is.
/// `wanted(i)` (visit_points_where) leaves out the points it rejects (their lateral state is not computed).
template <class L, class F, class Wanted>
FASTFRENET_HD FASTFRENET_INLINE inline void visit_points_where(const GroupShape& shape,
                                                 const LateralBasis<lane_value_t<L>>& lb, std::size_t n,
                                                 const LateralLanes<L>& lat, F& point, const Wanted& wanted) {
  using T = lane_value_t<L>;
  const L zero = broadcast<L>(T(0));
  const L c3 = lat.c3, c4 = lat.c4, c5 = lat.c5, end_d = lat.end_d;
  const std::size_t n_lat = shape.arc_mode ? n : shape.n_poly;
  for (std::size_t i = 0; i < n_lat; ++i) {
    if (!wanted(i)) continue;
    const L d = fmadd(c5, broadcast<L>(lb.p5[i]),
                      fmadd(c4, broadcast<L>(lb.p4[i]), fmadd(c3, broadcast<L>(lb.p3[i]), broadcast<L>(lb.base[i]))));
    const L du = fmadd(c5, broadcast<L>(lb.q5[i]),
                       fmadd(c4, broadcast<L>(lb.q4[i]), fmadd(c3, broadcast<L>(lb.q3[i]), broadcast<L>(lb.base_u[i]))));
    const L duu = fmadd(c5, broadcast<L>(lb.r5[i]),
                        fmadd(c4, broadcast<L>(lb.r4[i]), fmadd(c3, broadcast<L>(lb.r3[i]), broadcast<L>(lb.base_uu[i]))));
    point(i, d, du, duu, false);
  }
  std::size_t i = n_lat;
  if (!shape.arc_mode && shape.exact_end && i < n) {  // the exact end state at t1
    if (wanted(i)) point(i, end_d, lat.end_du, lat.end_duu, false);
    ++i;
  }
  for (; i < n; ++i)
    if (wanted(i)) point(i, end_d, zero, zero, true);  // extension: d held, d' = d'' = 0
}

/// Every point (visit_points_where with every point wanted).
template <class L, class F>
FASTFRENET_HD FASTFRENET_INLINE inline void visit_points(const GroupShape& shape,
                                           const LateralBasis<lane_value_t<L>>& lb, std::size_t n,
                                           const LateralLanes<L>& lat, F& point) {
  visit_points_where<L>(shape, lb, n, lat, point, [](std::size_t) { return true; });
}

/// The fused kernel for the lane_width<L> lateral variants of group g starting at slot `base`. Writes per-slot
/// results for all lanes (padding lanes lie inside the group's padded slots and are never reported).
/// kKeep: write per-point states to the sink instead of the per-slot results. A separate instantiation, so the hot loop has no call in it
/// (a call would force every accumulator out of the vector registers).
/// kPack = K > 1: the lanes are K groups' (PackedGroups `pack`, whose part 0 is shape / tab / base / lateral);
/// per-point group values are blended.
template <class L, bool kKeep, std::size_t kPack = 1>
FASTFRENET_HD inline void evaluate_lanes(const BatchPointers& b, const GroupShape& shape, const GroupTable<lane_value_t<L>>& tab,
                           const EvaluationSettings& st, const PointSink* sink, std::size_t base,
                           std::size_t lateral, const PackedGroups<L>* pack = nullptr) {
  using T = lane_value_t<L>;
  constexpr std::size_t W = lane_width<L>;
  constexpr bool kPacked = kPack > 1;
  constexpr std::size_t P = W / kPack;  // lanes per group
  static_assert(!(kPacked && kKeep), "packed vectors write per-slot results only");
  static_assert(kPack == 1 || kPack == 2 || kPack == 4, "a vector holds 1, 2 or 4 groups");
  const std::size_t n = st.grid.points;
  const L zero = broadcast<L>(T(0));
  const L none = broadcast<L>(static_cast<T>(n));
  const L min_one_krd = broadcast<L>(static_cast<T>(kMinOneKrD));
  const double dt = st.grid.dt;
  LateralLanes<L> lat;
  // part_below[m]: the lanes of parts below m (m = 1 .. kPack - 1).
  lane_mask_t<L> part_below[4]{};
  if constexpr (kPacked) {
    lat = load_lateral_parts<L, kPack>(b, pack->lateral);
    alignas(64) T lane[W];
    for (std::size_t j = 0; j < W; ++j) lane[j] = static_cast<T>(j);
    for (std::size_t m = 1; m < kPack; ++m) part_below[m] = load<L>(lane) < broadcast<L>(static_cast<T>(m * P));
  } else {
    lat = load_lateral<L>(b, lateral);
  }
  // A group value per lane: value(k) of each lane's group k (a tree of selects over the parts).
  const auto blend = [&](const auto& value) FASTFRENET_INLINE {
    if constexpr (kPack == 4)
      return select(part_below[2], select(part_below[1], value(0), value(1)), select(part_below[3], value(2), value(3)));
    else if constexpr (kPack == 2)
      return select(part_below[1], value(0), value(1));
    else
      return value(0);
  };
  // The parts' tables and shapes, in locals (the loop then reads them without reloading the pointers).
  const TablePoint<T>* points[kPack];
  const GroupShape* shapes[kPack];
  std::size_t bases[kPack];
  for (std::size_t k = 0; k < kPack; ++k) {
    points[k] = kPacked ? pack->tab[k]->point : tab.point;
    shapes[k] = kPacked ? pack->shape[k] : &shape;
    bases[k] = kPacked ? pack->base[k] : base;
  }
  const auto per_group = [&](double GroupShape::*field) FASTFRENET_INLINE {
    return blend([&](std::size_t k) FASTFRENET_INLINE { return broadcast<L>(static_cast<T>(shapes[k]->*field)); });
  };
  using Field = T TablePoint<T>::*;
  const auto table = [&](Field field, std::size_t i) FASTFRENET_INLINE {
    return blend([&](std::size_t k) FASTFRENET_INLINE { return broadcast<L>(points[k][i].*field); });
  };
  const L end_d = lat.end_d;

  L validity = blend([&](std::size_t k) FASTFRENET_INLINE { return broadcast<L>(static_cast<T>(shapes[k]->path_bad)); });
  if (shape.arc_mode && shape.u1 < kMinArcLength)  // no arc length to move sideways on
    validity = select(abs(end_d - broadcast<L>(static_cast<T>(b.lat_initial[0]))) > zero, zero, validity);
  std::int32_t rows[W];  // PointStates row per lane (kKeep only)
  if constexpr (kKeep)
    for (std::size_t j = 0; j < W; ++j) rows[j] = sink->row(base + j);
  KinematicChecker<L> checks(st.limits, dt, n);
  CostAccumulator<L> costs(st.weights.desired_velocity, st.weights.desired_offset);
  const bool tail_norm = st.weights.velocity_offset_form == VelocityOffsetForm::frenetix_tail_norm;
  const std::size_t tail_first = n - n / 2;  // the frenetix form's tail: the last floor(n / 2) points
  L prev_kappa = zero, prev_a = zero, prev_d_tt = zero;
  L first_d = zero, first_v = zero, first_a = zero, last_d = zero, last_v = zero;

  // One point: lateral state (d, d_u, d_uu in the lateral variable u) -> Cartesian -> checks and costs.
  auto point = [&](std::size_t i, L d, L du, L duu, bool parallel) FASTFRENET_INLINE {
    const L sd = table(&TablePoint<T>::s_dot, i);
    const L sdd = table(&TablePoint<T>::s_ddot, i);
    const L kr = table(&TablePoint<T>::kappa_r, i);
    const L dkr = table(&TablePoint<T>::dkappa_r, i);
    L d_s = zero, d_t = zero, d_tt = zero;
    CartesianMotion<L> m;
    if (parallel) {
      m = frenet_to_cartesian_parallel(d, kr, dkr, sd, sdd);
    } else if (!shape.arc_mode) {  // d(t): d_s = d_t / s_dot, d_ss = (d_tt - d_s s_ddot) / s_dot^2
      d_t = du, d_tt = duu;
      d_s = du * table(&TablePoint<T>::inv_s_dot, i);
      const L d_ss = fmadd(-d_s, sdd, duu) * table(&TablePoint<T>::inv_s_dot2, i);
      m = frenet_to_cartesian(d, d_s, d_ss, kr, dkr, sd, sdd);
    } else {  // d(sigma): d_t = d_s s_dot, d_tt = d_ss s_dot^2 + d_s s_ddot
      d_s = du;
      d_t = du * sd;
      d_tt = fmadd(duu, sd * sd, du * sdd);
      m = frenet_to_cartesian(d, du, duu, kr, dkr, sd, sdd);
    }
    const L idx = broadcast<L>(tab.point[i].index);
    validity = min_where(m.one_krd <= min_one_krd, validity, idx);
    if (i <= shape.check_last) checks.update(idx, i > 0, m.kappa, prev_kappa, m.v, m.a);
    costs.add(d, m.v, m.a, i > 0 ? m.a - prev_a : zero);
    if (tail_norm && i >= tail_first) costs.add_tail_velocity(m.v);
    if (i == 0) first_d = d, first_v = m.v, first_a = m.a;
    last_d = d, last_v = m.v;
    if (shape.arc_mode) {
      if (i > 0) costs.add_lateral_jerk(d_tt - prev_d_tt);
      prev_d_tt = d_tt;
    }
    if constexpr (kKeep) sink_point(*sink, rows, tab, i, dt, d, d_s, d_t, d_tt, m, i > 0 ? prev_kappa : m.kappa);
    prev_kappa = m.kappa;
    prev_a = m.a;
  };
  visit_points<L>(shape, *tab.lateral, n, lat, point);

  // Per-trajectory results: the kernel's cost terms and their weighted sum (obstacle terms are the obstacle
  // stage's, see TrajectoryBatch::cost).
  const SampledCosts<L> sc = costs.finish(dt, first_d, first_v, first_a, last_d, last_v, prev_a, tail_norm);
  const Coefficients<L> lat_c{zero, zero, zero, lat.c3, lat.c4, lat.c5};
  const L lat_jerk =
      shape.arc_mode ? sc.lateral_jerk_fd : squared_jerk_integral(lat_c, broadcast<L>(static_cast<T>(shape.u1)));
  const L lon_jerk = per_group(&GroupShape::lon_jerk);
  const L terms[soa::kNumKernelCostTerms] = {sc.acceleration, sc.jerk, lat_jerk, lon_jerk, sc.velocity_offset,
                                             sc.distance};
  L total = zero;
  for (std::size_t k = 0; k < soa::kNumKernelCostTerms; ++k)
    total = fmadd(broadcast<L>(static_cast<T>(st.weights.weight[k])), terms[k], total);
  // NaN/Inf states cannot be judged: never report them feasible.
  validity = select(abs(total) < broadcast<L>(std::numeric_limits<T>::infinity()), validity, zero);

  if constexpr (kKeep) {  // per-point states only: the batch's results stay as evaluate() wrote them (an obstacle
                         // stage may have added to total_cost since)
    if (n > 1) {  // curvature rate at point 0: the forward difference, i.e. point 1's value
      for (std::size_t j = 0; j < W; ++j) {
        const std::int32_t row = rows[j];
        if (row < 0) continue;
        auto& ps = *sink->states;
        const auto r = static_cast<std::size_t>(row);
        ps.value(soa::PointQuantity::curvature_rate, r, 0) = ps.value(soa::PointQuantity::curvature_rate, r, 1);
      }
    }
    return;
  }
  const L firsts[soa::kNumChecks] = {validity, checks.acceleration, checks.curvature, checks.curvature_rate,
                                     checks.yaw_rate};
  L worst = none;
  for (const L& f : firsts) worst = min(worst, f);
  // put(slot, lane) for every slot the vector writes. Packed: lanes [k P, (k + 1) P) are group k's slots
  // base[k].., each group's slots up to base[k] + W that no lane covers are padding and get their group's first
  // lane, which is what the unpacked kernel computes there (padding lateral slots copy the group's first lane).
  // The lanes are compile-time constants once unrolled (no index tables; unpacked copies vectorise).
  const auto for_outputs = [&](const auto& put) FASTFRENET_INLINE {
    if constexpr (kPacked) {
      for (std::size_t k = 0; k < kPack; ++k)
        for (std::size_t j = 0; j < W; ++j) put(bases[k] + j, k * P + (j < P ? j : 0));
    } else {
      for (std::size_t j = 0; j < W; ++j) put(base + j, j);
    }
  };
  alignas(64) T tmp[W];
  for (std::size_t k = 0; k < soa::kNumChecks; ++k) {
    store(firsts[k], tmp);
    std::int16_t* out = b.first_violation[k];
    for_outputs([&](std::size_t slot, std::size_t lane) FASTFRENET_INLINE {
      const T v = tmp[lane];
      out[slot] = v < static_cast<T>(n) ? static_cast<std::int16_t>(v) : soa::kNoViolation;
    });
  }
  store(worst, tmp);
  for_outputs([&](std::size_t slot, std::size_t lane) FASTFRENET_INLINE {
    b.feasible[slot] = tmp[lane] < static_cast<T>(n) ? 0 : 1;
  });
  for (std::size_t k = 0; k < soa::kNumKernelCostTerms; ++k) {
    store(terms[k], tmp);
    float* out = b.cost[k];
    for_outputs([&](std::size_t slot, std::size_t lane) FASTFRENET_INLINE { out[slot] = static_cast<float>(tmp[lane]); });
  }
  store(total, tmp);
  for_outputs([&](std::size_t slot, std::size_t lane) FASTFRENET_INLINE {
    b.total_cost[slot] = static_cast<double>(tmp[lane]);
  });
}

/// The fused kernel for all slots of group g, one vector of lanes at a time. (Finishing a group's partial last
/// vector on narrower SSE/AVX2 vectors was measured slower on Zen 5, where a 512-bit instruction costs what a
/// narrower one does: what counts is the number of vectors.)
template <class L>
inline void evaluate_group(const BatchPointers& b, std::size_t g, const ReferencePathView& path,
                           const EvaluationSettings& st, const PointSink* sink,
                           const LateralBasis<lane_value_t<L>>& time_basis, GroupTable<lane_value_t<L>>& tab) {
  constexpr std::size_t W = lane_width<L>;
  const GroupShape shape = fill_group_table(b, g, path, st, sink != nullptr, time_basis, tab);
  const std::size_t begin = b.group_slot_begin[g];
  const std::size_t end = begin + b.group_count[g];
  const std::size_t lateral = b.group_lateral_begin[g];
#if !defined(__CUDACC__)
  if constexpr (twin_lanes_enabled<L>) {  // two vectors at a time (twin_lanes.hpp) where both hold trajectories
    if (sink == nullptr && st.twin_vectors) {
      for (std::size_t base = begin; base < end;) {
        if (base + W < end) {
          evaluate_lanes<Twin<L>, false>(b, shape, tab, st, nullptr, base, lateral + base - begin);
          base += 2 * W;
        } else {
          evaluate_lanes<L, false>(b, shape, tab, st, nullptr, base, lateral + base - begin);
          base += W;
        }
      }
      return;
    }
  }
#endif
  for (std::size_t base = begin; base < end; base += W) {
    if (sink == nullptr) evaluate_lanes<L, false>(b, shape, tab, st, sink, base, lateral + base - begin);
    else if (sink_wants<L>(sink, base)) evaluate_lanes<L, true>(b, shape, tab, st, sink, base, lateral + base - begin);
  }
}

/// How many groups from g on share one vector of W lanes: 4 where g .. g + 3 can pair and hold at most W / 4
/// trajectories each, else 2 where g and g + 1 can pair, else 1 (PackedGroups).
inline std::size_t pack_size(const BatchPointers& b, std::size_t g, std::size_t W) {
  if (g + 1 >= b.group_size || !can_pair(b, g, g + 1, W)) return 1;
  if (W >= 16 && g + 3 < b.group_size && can_pair(b, g + 1, g + 2, W) && can_pair(b, g + 2, g + 3, W)) {
    bool small = true;
    for (std::size_t k = g; k < g + 4; ++k) small = small && b.group_count[k] <= W / 4;
    if (small) return 4;
  }
  return 2;
}

/// Evaluates groups [g0, g1) with lane type L. The tables live on the stack (~32 KB each in float, ~56 KB in
/// double; four with PackedGroups of 16 lanes, else two): no allocation per call. Neighbouring small groups share
/// vectors (PackedGroups) unless st.pair_small_groups is off; the results are the same either way.
template <class L>
inline void evaluate_groups(const BatchPointers& b, const ReferencePathView& path, const EvaluationSettings& st,
                            const PointSink* sink, std::size_t g0, std::size_t g1) {
  using T = lane_value_t<L>;
  constexpr std::size_t W = lane_width<L>;
  LateralBasis<T> time_basis;
  fill_time_basis(b, st, time_basis);
  GroupTable<T> tab;
  if constexpr (W >= 2) {
    if (sink == nullptr && st.pair_small_groups) {
      // Which groups share a vector is a property of the batch, not of how threads split it: each run of
      // consecutive groups that can pair is cut into packs (pack_size) from its first group on. A range [g0, g1)
      // starts after the pack that holds g0 when that pack begins before it, and its last pack may reach past g1.
      std::size_t g = g0;
      if (g < g1) {
        std::size_t start = g;
        while (start > 0 && can_pair(b, start - 1, start, W)) --start;
        while (start < g) start += pack_size(b, start, W);
        g = start;
      }
      constexpr std::size_t kTables = W >= 16 ? 4 : 2;
      GroupTable<T> second;
      GroupTable<T> third_fourth[kTables - 2 > 0 ? kTables - 2 : 1];
      GroupShape shapes[kTables];
      PackedGroups<L> pack{};
      while (g < g1) {
        const std::size_t k_groups = pack_size(b, g, W);
        if (k_groups == 1) {
          evaluate_group<L>(b, g, path, st, sink, time_basis, tab);
          ++g;
          continue;
        }
        for (std::size_t k = 0; k < k_groups; ++k) {
          GroupTable<T>& t = k == 0 ? tab : (k == 1 ? second : third_fourth[k - 2]);
          shapes[k] = fill_group_table(b, g + k, path, st, false, time_basis, t);
          pack.tab[k] = &t, pack.shape[k] = &shapes[k];
          pack.base[k] = b.group_slot_begin[g + k], pack.lateral[k] = b.group_lateral_begin[g + k];
        }
        if constexpr (kTables == 4) {
          if (k_groups == 4) {
            evaluate_lanes<L, false, 4>(b, shapes[0], tab, st, nullptr, pack.base[0], pack.lateral[0], &pack);
            g += 4;
            continue;
          }
        }
        evaluate_lanes<L, false, 2>(b, shapes[0], tab, st, nullptr, pack.base[0], pack.lateral[0], &pack);
        g += 2;
      }
      return;
    }
  }
  for (std::size_t g = g0; g < g1; ++g) evaluate_group<L>(b, g, path, st, sink, time_basis, tab);
}

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET
