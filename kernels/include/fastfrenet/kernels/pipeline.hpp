#pragma once
/// \file
/// The fused kernel over one group of a TrajectoryBatch: lateral polynomials, Werling transform, feasibility checks
/// and cost terms for every lane (lateral variant) and every point, without per-point storage.
///
/// Work split (docs/architecture.md): everything that depends only on the group (the longitudinal profile s(t)
/// and the reference path at s(t)) is computed once per point in double and broadcast; lanes run across the
/// lateral variants, so the lane loop has no gathers. Violations are kept as the running minimum of the violating
/// point index per check, costs as per-lane accumulators; only per-trajectory values are written.

#include <cmath>
#include <cstdint>
#include <limits>

#include "fastfrenet/kernels/batch_pointers.hpp"
#include "fastfrenet/kernels/frenet_to_cartesian.hpp"
#include "fastfrenet/kernels/lanes.hpp"
#include "fastfrenet/kernels/path_lookup.hpp"
#include "fastfrenet/kernels/polynomial.hpp"

namespace fastfrenet::kernels::FASTFRENET_TARGET {

/// Below this speed, d_s = d_dot / s_dot is taken as 0 (the frame is stationary).
inline constexpr double kMinSpeedForArcDerivatives = 1e-3;
/// 1 - kappa_r d must stay above this (the point would be at or beyond the reference's centre of curvature).
inline constexpr double kMinOneKrD = 1e-3;
/// Time tolerance when matching t1 to a grid point.
inline constexpr double kTimeEps = 1e-9;
/// Arc lengths below this cannot carry a lateral move in low-velocity mode.
inline constexpr double kMinArcLength = 1e-6;

/// Per-point values shared by all lanes of a group (computed in double, stored in the lane precision).
template <class T>
struct GroupTable {
  alignas(64) T s_dot[kMaxPoints];
  alignas(64) T s_ddot[kMaxPoints];
  alignas(64) T inv_s_dot[kMaxPoints];
  alignas(64) T inv_s_dot2[kMaxPoints];
  alignas(64) T u[kMaxPoints];  ///< lateral polynomial variable: t, or s - s0
  alignas(64) T kappa_r[kMaxPoints];
  alignas(64) T dkappa_r[kMaxPoints];
  // Only with a PointSink:
  alignas(64) double s[kMaxPoints];
  alignas(64) double x_r[kMaxPoints];
  alignas(64) double y_r[kMaxPoints];
  alignas(64) double theta_r[kMaxPoints];
  alignas(64) double cos_r[kMaxPoints];
  alignas(64) double sin_r[kMaxPoints];
};

/// Group scalars derived while filling the table.
struct GroupShape {
  std::size_t n_poly;       ///< points [0, n_poly) are on the polynomials (t < t1)
  bool exact_end;           ///< point n_poly lies on t1: it takes the exact end state
  std::size_t check_last;   ///< last point the kinematic checks look at
  std::size_t path_bad;     ///< first point whose s is off the reference path (points if none)
  bool arc_mode;
  double u1;
  double lon_jerk;          ///< int_0^t1 s'''^2 dt
};

template <class T>
inline GroupShape fill_group_table(const BatchPointers& b, std::size_t g, const ReferencePathView& path,
                                   const EvaluationSettings& st, bool with_pose, GroupTable<T>& tab) {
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
  for (std::size_t i = 0; i < n; ++i) {
    if (static_cast<double>(i) * dt >= t1 - kTimeEps) {
      shape.n_poly = i;
      shape.exact_end = std::abs(static_cast<double>(i) * dt - t1) <= kTimeEps;
      break;
    }
  }
  const std::size_t last_on_poly = shape.exact_end ? shape.n_poly : shape.n_poly - 1;
  shape.check_last = st.check_whole_horizon ? n - 1 : (last_on_poly < n ? last_on_poly : n - 1);
  shape.lon_jerk = squared_jerk_integral(lon, t1);

  const double s1 = b.group_s1[g], v1 = b.group_v1[g], a1 = b.group_a1[g];
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt;
    double s, sd, sdd;
    if (i < shape.n_poly) {
      const PolyValue<double> p = evaluate_polynomial(lon, t);
      s = p.p, sd = p.dp, sdd = p.ddp;
    } else if (i == shape.n_poly && shape.exact_end) {
      s = s1, sd = v1, sdd = a1;
    } else {  // extension to the horizon: constant speed along the road
      s = s1 + v1 * (t - t1), sd = v1, sdd = 0.0;
    }
    const ReferenceSample ref = sample_reference(path, s, with_pose);
    if (!ref.in_range && shape.path_bad == n) shape.path_bad = i;
    double u = t;
    if (shape.arc_mode) {
      u = s - b.s0;
      u = u < 0.0 ? 0.0 : (u > shape.u1 ? shape.u1 : u);
    }
    const double inv_sd = sd > kMinSpeedForArcDerivatives ? 1.0 / sd : 0.0;
    tab.s_dot[i] = static_cast<T>(sd);
    tab.s_ddot[i] = static_cast<T>(sdd);
    tab.inv_s_dot[i] = static_cast<T>(inv_sd);
    tab.inv_s_dot2[i] = static_cast<T>(inv_sd * inv_sd);
    tab.u[i] = static_cast<T>(u);
    tab.kappa_r[i] = static_cast<T>(ref.kappa);
    tab.dkappa_r[i] = static_cast<T>(ref.dkappa);
    if (with_pose) {
      tab.s[i] = s;
      tab.x_r[i] = ref.x;
      tab.y_r[i] = ref.y;
      tab.theta_r[i] = ref.theta;
      tab.cos_r[i] = ref.cos_theta;
      tab.sin_r[i] = ref.sin_theta;
    }
  }
  return shape;
}

/// Writes the lanes of `v` that the sink wants into PointStates.
template <class L>
inline void sink_lanes(const PointSink& sink, std::size_t base, soa::PointQuantity q, std::size_t i, L v) {
  using T = lane_value_t<L>;
  alignas(64) T tmp[lane_width<L>];
  store(v, tmp);
  for (std::size_t j = 0; j < lane_width<L>; ++j) {
    const std::int32_t row = sink.row_of_slot[base + j];
    if (row >= 0) sink.states->value(q, static_cast<std::size_t>(row), i) = static_cast<double>(tmp[j]);
  }
}

template <class L>
inline bool sink_wants(const PointSink* sink, std::size_t base) {
  if (sink == nullptr) return false;
  for (std::size_t j = 0; j < lane_width<L>; ++j)
    if (sink->row_of_slot[base + j] >= 0) return true;
  return false;
}

/// The fused kernel for the slots of group g, lane_width<L> lateral variants at a time.
template <class L>
inline void evaluate_group(const BatchPointers& b, std::size_t g, const ReferencePathView& path,
                           const EvaluationSettings& st, const PointSink* sink, GroupTable<lane_value_t<L>>& tab) {
  using T = lane_value_t<L>;
  using M = lane_mask_t<L>;
  constexpr std::size_t W = lane_width<L>;
  const std::size_t n = st.grid.points;
  const GroupShape shape = fill_group_table(b, g, path, st, sink != nullptr, tab);

  const T dt = static_cast<T>(st.grid.dt);
  const L a_max = broadcast<L>(static_cast<T>(st.limits.a_max));
  const L v_switch = broadcast<L>(static_cast<T>(st.limits.v_switch));
  const L a_max_v_switch = broadcast<L>(static_cast<T>(st.limits.a_max * st.limits.v_switch));
  const L kappa_max = broadcast<L>(static_cast<T>(st.limits.kappa_max));
  const L dkappa_step_max = broadcast<L>(static_cast<T>(st.limits.kappa_dot_max * st.grid.dt));
  const L v_des = broadcast<L>(static_cast<T>(st.weights.desired_velocity));
  const L zero = broadcast<L>(T(0));
  const L none = broadcast<L>(static_cast<T>(n));
  const L min_one_krd = broadcast<L>(static_cast<T>(kMinOneKrD));

  const std::size_t begin = b.group_slot_begin[g];
  const std::size_t end = begin + b.group_count[g];
  for (std::size_t base = begin; base < end; base += W) {
    Coefficients<L> c;
    for (int k = 0; k < 6; ++k) c[k] = load_from_double<L>(b.lat[k] + base);
    const L end_d = load_from_double<L>(b.lat_d1 + base);
    const L end_du = load_from_double<L>(b.lat_d1_u + base);
    const L end_duu = load_from_double<L>(b.lat_d1_uu + base);
    const bool keep = sink_wants<L>(sink, base);

    // Running first-violation index per check (n = none).
    L first_validity = broadcast<L>(static_cast<T>(shape.path_bad));
    if (shape.arc_mode && shape.u1 < kMinArcLength) {  // no arc length to move sideways on
      first_validity = select(abs(end_d - c[0]) > zero, zero, first_validity);
    }
    L first_acc = none, first_kappa = none, first_dkappa = none, first_yaw = none;
    L j_acc = zero, j_jerk = zero, j_dist = zero, j_vel = zero, j_lat_fd = zero;
    L prev_kappa = zero, prev_a = zero, prev_d_tt = zero, v = zero;

    for (std::size_t i = 0; i < n; ++i) {
      L d, du, duu;
      if (i < shape.n_poly) {
        const PolyValue<L> p = evaluate_polynomial(c, broadcast<L>(tab.u[i]));
        d = p.p, du = p.dp, duu = p.ddp;
      } else if (i == shape.n_poly && shape.exact_end) {
        d = end_d, du = end_du, duu = end_duu;
      } else {
        d = end_d, du = zero, duu = zero;
      }
      const L sd = broadcast<L>(tab.s_dot[i]);
      const L sdd = broadcast<L>(tab.s_ddot[i]);
      L d_s, d_ss, d_t, d_tt;
      if (!shape.arc_mode) {
        d_t = du, d_tt = duu;
        d_s = du * broadcast<L>(tab.inv_s_dot[i]);
        d_ss = fmadd(-d_s, sdd, duu) * broadcast<L>(tab.inv_s_dot2[i]);
      } else {
        d_s = du, d_ss = duu;
        d_t = du * sd;
        d_tt = fmadd(duu, sd * sd, du * sdd);
      }
      const CartesianMotion<L> m =
          frenet_to_cartesian(d, d_s, d_ss, broadcast<L>(tab.kappa_r[i]), broadcast<L>(tab.dkappa_r[i]), sd, sdd);
      v = m.v;
      const L idx = broadcast<L>(static_cast<T>(i));
      first_validity = min(first_validity, select(m.one_krd <= min_one_krd, idx, none));
      if (i <= shape.check_last) {
        const M over_switch = m.v > v_switch;
        const M acc_bad = (m.a < -a_max) | (over_switch & (m.a * m.v > a_max_v_switch)) |
                          ((!over_switch) & (m.a > a_max));
        first_acc = min(first_acc, select(acc_bad, idx, none));
        first_kappa = min(first_kappa, select(abs(m.kappa) > kappa_max, idx, none));
        first_yaw = min(first_yaw, select(abs(m.v * m.kappa) > kappa_max * m.v, idx, none));
        if (i > 0) first_dkappa = min(first_dkappa, select(abs(m.kappa - prev_kappa) > dkappa_step_max, idx, none));
      }
      const T w = (i == 0 || i == n - 1) ? T(0.5) * dt : dt;  // trapezoid weights
      const L wl = broadcast<L>(w);
      j_acc = fmadd(wl * m.a, m.a, j_acc);
      j_dist = fmadd(wl * d, d, j_dist);
      j_vel = fmadd(wl, abs(m.v - v_des), j_vel);
      if (i > 0) {
        const L da = m.a - prev_a;
        j_jerk = fmadd(da, da, j_jerk);
        const L dtt = d_tt - prev_d_tt;
        j_lat_fd = fmadd(dtt, dtt, j_lat_fd);
      }
      if (keep) {
        using Q = soa::PointQuantity;
        const L sin_r = broadcast<L>(static_cast<T>(tab.sin_r[i])), cos_r = broadcast<L>(static_cast<T>(tab.cos_r[i]));
        sink_lanes(*sink, base, Q::s, i, broadcast<L>(static_cast<T>(tab.s[i])));
        sink_lanes(*sink, base, Q::s_dot, i, sd);
        sink_lanes(*sink, base, Q::s_ddot, i, sdd);
        sink_lanes(*sink, base, Q::d, i, d);
        sink_lanes(*sink, base, Q::d_dot, i, d_t);
        sink_lanes(*sink, base, Q::d_ddot, i, d_tt);
        sink_lanes(*sink, base, Q::x, i, fmadd(-d, sin_r, broadcast<L>(static_cast<T>(tab.x_r[i]))));
        sink_lanes(*sink, base, Q::y, i, fmadd(d, cos_r, broadcast<L>(static_cast<T>(tab.y_r[i]))));
        sink_lanes(*sink, base, Q::heading, i,
                   atan2(d_s, m.one_krd) + broadcast<L>(static_cast<T>(tab.theta_r[i])));
        sink_lanes(*sink, base, Q::curvature, i, m.kappa);
        sink_lanes(*sink, base, Q::curvature_rate, i, i > 0 ? (m.kappa - prev_kappa) / broadcast<L>(dt) : zero);
        sink_lanes(*sink, base, Q::velocity, i, m.v);
        sink_lanes(*sink, base, Q::acceleration, i, m.a);
        sink_lanes(*sink, base, Q::yaw_rate, i, m.v * m.kappa);
      }
      prev_kappa = m.kappa, prev_a = m.a, prev_d_tt = d_tt;
    }

    // Per-trajectory results.
    const L inv_dt = broadcast<L>(T(1) / dt);
    const L dv_end = v - v_des;
    const L lat_jerk = shape.arc_mode ? j_lat_fd * inv_dt : squared_jerk_integral(c, broadcast<L>(static_cast<T>(shape.u1)));
    alignas(64) T out_first[soa::kNumChecks][W];
    alignas(64) T out_cost[soa::kNumKernelCostTerms][W];
    store(first_validity, out_first[0]);
    store(first_acc, out_first[1]);
    store(first_kappa, out_first[2]);
    store(first_dkappa, out_first[3]);
    store(first_yaw, out_first[4]);
    store(j_acc, out_cost[0]);
    store(j_jerk * inv_dt, out_cost[1]);
    store(lat_jerk, out_cost[2]);
    store(broadcast<L>(static_cast<T>(shape.lon_jerk)), out_cost[3]);
    store(fmadd(dv_end, dv_end, j_vel), out_cost[4]);
    store(j_dist, out_cost[5]);
    const std::size_t lanes = end - base < W ? end - base : W;
    for (std::size_t j = 0; j < lanes; ++j) {
      const std::size_t slot = base + j;
      bool ok = true;
      for (std::size_t k = 0; k < soa::kNumChecks; ++k) {
        const auto f = static_cast<std::size_t>(out_first[k][j]);
        const bool violated = f < n;
        b.first_violation[k][slot] = violated ? static_cast<std::int16_t>(f) : soa::kNoViolation;
        ok = ok && !violated;
      }
      b.feasible[slot] = ok ? 1 : 0;
      double total = 0.0;
      for (std::size_t k = 0; k < soa::kNumCostTerms; ++k) {
        if (k < soa::kNumKernelCostTerms) b.cost[k][slot] = static_cast<double>(out_cost[k][j]);
        total += st.weights.weight[k] * b.cost[k][slot];
      }
      if (!std::isfinite(total) && ok) {  // NaN/Inf states cannot be judged: never report them feasible
        b.first_violation[static_cast<std::size_t>(soa::Check::frenet_validity)][slot] = 0;
        b.feasible[slot] = 0;
      }
      b.total_cost[slot] = total;
    }
    if (keep && n > 1) {  // the curvature rate at point 0 is the forward difference (same as point 1)
      for (std::size_t j = 0; j < lanes; ++j) {
        const std::int32_t row = sink->row_of_slot[base + j];
        if (row < 0) continue;
        auto& ps = *sink->states;
        ps.value(soa::PointQuantity::curvature_rate, row, 0) = ps.value(soa::PointQuantity::curvature_rate, row, 1);
      }
    }
  }
}

/// Evaluates groups [g0, g1) with lane type L.
template <class L>
inline void evaluate_groups(const BatchPointers& b, const ReferencePathView& path, const EvaluationSettings& st,
                            const PointSink* sink, std::size_t g0, std::size_t g1) {
  GroupTable<lane_value_t<L>> tab;  // on the stack: no allocation per call
  for (std::size_t g = g0; g < g1; ++g) evaluate_group<L>(b, g, path, st, sink, tab);
}

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET
