#pragma once
/// \file
/// The obstacle cost terms for one ego pose and one predicted obstacle position (lane-generic): collision
/// probability, inverse squared distance and inverse Mahalanobis distance. docs/math.md derives them.

#include <cmath>
#include <iterator>

#include "fastfrenet/kernels/lanes.hpp"
#include "fastfrenet/kernels/obstacle_counters.hpp"

namespace fastfrenet::kernels {

/// Standard deviations beyond which the Gaussian's mass is neglected: a convex set at distance r from the mean lies
/// in a half-plane at that distance, whose mass is Phi(-r / sigma_max) <= Phi(-5) = 2.9e-7.
inline constexpr double kCullSigmas = 5.0;
/// Conditional standard deviations by which the ego's extent along its heading must contain u | v over the whole
/// window for the inner factor to count as 1 (2 Phi(-5.3) = 1.2e-7).
inline constexpr double kInnerSigmas = 5.3;
/// The quadrature window of the collision probability, in conditional standard deviations: the mass outside is
/// 2 Phi(-4.5) = 6.8e-6.
inline constexpr double kWindowSigmas = 4.5;

}  // namespace fastfrenet::kernels

namespace fastfrenet::kernels::FASTFRENET_TARGET {

/// erf(x) = 1 - 1 / (1 + a1 x + ... + a6 x^6)^16 for x >= 0, odd in x (Abramowitz & Stegun 7.1.28: absolute
/// error <= 3e-7). Branch-free and without exp, so it costs a dozen instructions per lane; the same formula in
/// every backend (the collision probability needs 1e-4, see collision_probability).
template <class L>
FASTFRENET_HD FASTFRENET_INLINE inline L erf_lanes(L x) {
  using T = lane_value_t<L>;
  const L ax = min(abs(x), broadcast<L>(T(10)));  // beyond 10 the result is 1 in every precision
  L p = fmadd(broadcast<L>(static_cast<T>(0.0000430638)), ax, broadcast<L>(static_cast<T>(0.0002765672)));
  p = fmadd(p, ax, broadcast<L>(static_cast<T>(0.0001520143)));
  p = fmadd(p, ax, broadcast<L>(static_cast<T>(0.0092705272)));
  p = fmadd(p, ax, broadcast<L>(static_cast<T>(0.0422820123)));
  p = fmadd(p, ax, broadcast<L>(static_cast<T>(0.0705230784)));
  p = fmadd(p, ax, broadcast<L>(T(1)));
  p = p * p, p = p * p, p = p * p, p = p * p;  // ^16
  const L e = broadcast<L>(T(1)) - reciprocal(p);
  return select(x < broadcast<L>(T(0)), -e, e);
}

/// One predicted obstacle position at one time step, as the terms need it (the stage broadcasts these).
template <class T>
struct ObstaclePoint {
  T x, y;                  ///< mean position
  T cov_xx, cov_xy, cov_yy;
  T inv_xx, inv_xy, inv_yy;  ///< the inverse covariance
  T reach;                 ///< kCullSigmas times the largest standard deviation: farther, the probability is < 3e-7
};

/// What the Gauss-Legendre quadrature of collision_probability needs for one vector of lanes (collision_probability
/// splits into the setup that fills it and the quadrature, so a caller can set up many calls first and then run their
/// quadratures back to back: those are independent of each other, which the CPU overlaps).
template <class L>
struct ProbabilityQuadrature {
  L mu, mv, beta, inv_s_sqrt2, inv_sigma_v, half, mid;
  L partial;                      ///< the result of the lanes that need no quadrature (clamped), 0 elsewhere
  lane_mask_t<L> needs;           ///< lanes whose result is the quadrature's
  int rule;                       ///< 0..3: 4, 6, 8 or 12 nodes
  int ends;                       ///< 0: both ends of [-hl, hl] count; 1: only the lower one; 2: only the upper one
};

/// The setup of collision_probability: culls and closed forms. Returns false when no lane needs the quadrature
/// (the result is then `q.partial`); else fills `q` for collision_probability_quadrature.
template <class L>
FASTFRENET_HD FASTFRENET_INLINE inline bool collision_probability_setup(L x, L y, L c, L s, L half_length, L half_width,
                                                                         const ObstaclePoint<lane_value_t<L>>& o,
                                                                         ProbabilityQuadrature<L>& q,
                                                                         ProbabilityCounters* count = nullptr) {
  using T = lane_value_t<L>;
  const L zero = broadcast<L>(T(0));
  q.partial = zero;
  const L dx = broadcast<L>(o.x) - x, dy = broadcast<L>(o.y) - y;
  const L mu = fmadd(c, dx, s * dy);   // mean along the heading
  const L mv = fmadd(c, dy, -s * dx);  // mean to the left
  // Cull by the distance from the mean to the rectangle against the largest standard deviation (cheap, before
  // the rotation of the covariance).
  const L ou = max(abs(mu) - half_length, zero), ov = max(abs(mv) - half_width, zero);
  const L reach = broadcast<L>(o.reach);
  auto active = fmadd(ou, ou, ov * ov) < reach * reach;
  if (count != nullptr) ++count->calls;
  if (!any_lane<L>(active)) {
    if (count != nullptr) ++count->culled_by_reach;
    return false;
  }
  const L sxx = broadcast<L>(o.cov_xx), sxy = broadcast<L>(o.cov_xy), syy = broadcast<L>(o.cov_yy);
  const L cc = c * c, ss = s * s, cs = c * s;
  const L suu = fmadd(cc, sxx, fmadd(broadcast<L>(T(2)) * cs, sxy, ss * syy));
  const L svv = fmadd(ss, sxx, fmadd(broadcast<L>(T(-2)) * cs, sxy, cc * syy));
  const L suv = fmadd(cs, syy - sxx, (cc - ss) * sxy);
  // Tighter cull per axis: the rectangle lies in the half-plane |u| <= hl (and |v| <= hw), whose mass is at most
  // Phi(-ou / sigma_u) (Phi(-ov / sigma_v)).
  const L five = broadcast<L>(static_cast<T>(kCullSigmas));
  active = active && (ou * ou < five * five * suu) && (ov * ov < five * five * svv);
  if (!any_lane<L>(active)) {
    if (count != nullptr) ++count->culled_by_axis;
    return false;
  }
  // Reciprocal square roots instead of divisions and square roots (rsqrt_full: full precision of the lane type).
  const L inv_sigma_v = rsqrt_full(svv), sigma_v = svv * inv_sigma_v, inv_svv = inv_sigma_v * inv_sigma_v;
  const L beta = suv * inv_svv;  // dm/dv of the conditional mean m(v) = mu + beta (v - mv)
  const L s2_cond = max(fmadd(-suv, beta, suu), suu * broadcast<L>(T(1e-12)));
  const L inv_s = rsqrt_full(s2_cond), s_cond = s2_cond * inv_s;
  const L window = broadcast<L>(static_cast<T>(kWindowSigmas)) * sigma_v;
  const L a = max(-half_width, mv - window), b = min(half_width, mv + window);
  const L half = max((b - a) * broadcast<L>(T(0.5)), zero);
  // Where u | v lies inside [-hl, hl] with 5.3 conditional standard deviations to spare over the whole window,
  // the inner factor is 1 (to 1.2e-7) and the mass is the v-marginal's over the window: two erf, no quadrature.
  const L m_a = fmadd(beta, a - mv, mu), m_b = fmadd(beta, b - mv, mu);
  const L margin = broadcast<L>(static_cast<T>(kInnerSigmas)) * s_cond;
  const auto inner_one = active && (max(abs(m_a), abs(m_b)) <= half_length - margin);
  if (any_lane<L>(inner_one)) {
    const L root_half = broadcast<L>(static_cast<T>(0.70710678118654752)) * inv_sigma_v;
    const L marginal = broadcast<L>(T(0.5)) * (erf_lanes((b - mv) * root_half) - erf_lanes((a - mv) * root_half));
    q.partial = select(inner_one, min(max(marginal, zero), broadcast<L>(T(1))), zero);
  }
  // Where u | v lies beyond one end of [-hl, hl] by 5.3 conditional standard deviations over the whole window, the
  // inner factor is 0 (to 6e-8): nothing to integrate either.
  const auto inner_zero = (min(m_a, m_b) >= half_length + margin) || (max(m_a, m_b) <= -half_length - margin);
  const auto needs_quadrature = active && !inner_one && !inner_zero;
  if (count != nullptr) {
    count->lanes_active += count_lanes<L>(active);
    count->lanes_closed_form += count_lanes<L>(inner_one);
    count->lanes_quadrature += count_lanes<L>(needs_quadrature);
    if (!any_lane<L>(needs_quadrature)) ++count->closed_form;
  }
  if (!any_lane<L>(needs_quadrature)) return false;
  // Gauss-Legendre with as few nodes as the window allows: what limits it is the window's width in standard
  // deviations of v, R = (b - a) / sigma_v (the inner factor varies no faster). Against a 200-node reference
  // the worst errors were 9e-6 (R < 2, 4 nodes), 2e-5 (R < 4, 6), 2e-5 (R < 6, 8) and 1e-5 (12 nodes, any R).
  const L ratio = select(needs_quadrature, broadcast<L>(T(2)) * half * inv_sigma_v, zero);
  q.rule = any_lane<L>(ratio >= broadcast<L>(T(6)))   ? 3
           : any_lane<L>(ratio >= broadcast<L>(T(4))) ? 2
           : any_lane<L>(ratio >= broadcast<L>(T(2))) ? 1
                                                      : 0;
  if (count != nullptr) ++count->quadrature[q.rule];
  // Where, in every lane to integrate, u | v lies below the upper end (above the lower end) by 5.3 conditional
  // standard deviations over the whole window, that end's erf is 1 (-1) to 1.2e-7, as for inner_one: one erf per
  // node instead of two.
  const auto upper_far = (half_length - max(m_a, m_b)) >= margin, lower_far = (min(m_a, m_b) + half_length) >= margin;
  q.ends = all_lanes<L>(!needs_quadrature || upper_far) ? 1 : (all_lanes<L>(!needs_quadrature || lower_far) ? 2 : 0);
  q.mu = mu, q.mv = mv, q.beta = beta, q.inv_sigma_v = inv_sigma_v, q.half = half, q.mid = (a + b) * broadcast<L>(T(0.5));
  q.inv_s_sqrt2 = broadcast<L>(static_cast<T>(0.70710678118654752)) * inv_s;
  q.needs = needs_quadrature;
  return true;
}

/// The quadrature of a set-up collision_probability call: its result in every lane (the setup's partial result in
/// the lanes that need none).
template <class L>
FASTFRENET_HD FASTFRENET_INLINE inline L collision_probability_quadrature(const ProbabilityQuadrature<L>& q, L half_length) {
  using T = lane_value_t<L>;
  const L zero = broadcast<L>(T(0));
  L sum = zero;
  auto rule = [&](const auto& xi, const auto& wk) FASTFRENET_INLINE {
    for (std::size_t k = 0; k < std::size(xi); ++k) {
      for (int side = 0; side < 2; ++side) {
        const L v = fmadd(q.half, broadcast<L>(static_cast<T>(side == 0 ? xi[k] : -xi[k])), q.mid);
        const L z = (v - q.mv) * q.inv_sigma_v;
        const L density = exp_lanes(broadcast<L>(T(-0.5)) * z * z);
        const L m = fmadd(q.beta, v - q.mv, q.mu);
        const L one = broadcast<L>(T(1));
        const L upper = q.ends == 1 ? one : erf_lanes((half_length - m) * q.inv_s_sqrt2);
        const L lower = q.ends == 2 ? -one : erf_lanes((-half_length - m) * q.inv_s_sqrt2);
        sum = fmadd(broadcast<L>(static_cast<T>(wk[k])) * density, upper - lower, sum);
      }
    }
  };
  // Nodes +-xi_k and weights w_k on [-1, 1].
  constexpr double xi4[2] = {0.3399810435848563, 0.8611363115940526};
  constexpr double wk4[2] = {0.6521451548625464, 0.3478548451374536};
  constexpr double xi6[3] = {0.2386191860831969, 0.6612093864662645, 0.9324695142031519};
  constexpr double wk6[3] = {0.4679139345726910, 0.3607615730481387, 0.1713244923791703};
  constexpr double xi8[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975362};
  constexpr double wk8[4] = {0.3626837833783617, 0.3137066458778869, 0.2223810344533744, 0.1012285362903771};
  constexpr double xi12[6] = {0.1252334085114689, 0.3678314989981802, 0.5873179542866175,
                              0.7699026741943047, 0.9041172563704748, 0.9815606342467192};
  constexpr double wk12[6] = {0.2491470458134027, 0.2334925365383546, 0.2031674267230657,
                              0.1600783285433464, 0.1069393259953191, 0.0471753363865114};
  if (q.rule == 0) rule(xi4, wk4);
  else if (q.rule == 1) rule(xi6, wk6);
  else if (q.rule == 2) rule(xi8, wk8);
  else rule(xi12, wk12);
  // phi(v) = exp(-z^2 / 2) / (sigma_v sqrt(2 pi)), 1 / sqrt(2 pi) = 0.3989...; Phi difference = erf difference / 2.
  const L p = sum * q.half * q.inv_sigma_v * broadcast<L>(static_cast<T>(0.5 * 0.39894228040143268));
  return select(q.needs, min(max(p, zero), broadcast<L>(T(1))), q.partial);
}

/// Probability that the obstacle's position, N(mean, cov), lies inside the ego rectangle centred at (x, y) with
/// heading (c, s) = (cos, sin) and half-sizes (half_length, half_width).
///
/// In the ego frame (u along the heading, v to the left) the mean is (mu, mv) and the covariance R^T cov R. The mass
/// over [-hl, hl] x [-hw, hw] is the integral over v of phi(v) [Phi((hl - m(v)) / s) - Phi((-hl - m(v)) / s)], with
/// the conditional mean m(v) and standard deviation s of u given v, exactly. The v-integral runs over the short side
/// clipped to +-4.5 sigma_v and uses Gauss-Legendre with 4 to 12 nodes by the window's width in standard deviations
/// (below); against brute-force integration the error is below 3e-5 for covariances up to 10:1 at any angle
/// (|rho| <= 0.8 in the ego frame) and grows for thinner ones (3e-3 at 50:1, docs/math.md).
/// Lanes farther than 5 standard deviations from the rectangle get 0, and lanes whose conditional distribution along
/// the heading lies well inside the rectangle get the closed form (the v-marginal's mass): no quadrature for either.
/// With `count`, the call's path is counted there (profiling).
template <class L>
FASTFRENET_HD FASTFRENET_INLINE inline L collision_probability(L x, L y, L c, L s, L half_length, L half_width,
                                             const ObstaclePoint<lane_value_t<L>>& o,
                                             ProbabilityCounters* count = nullptr) {
  ProbabilityQuadrature<L> q;
  if (!collision_probability_setup(x, y, c, s, half_length, half_width, o, q, count)) return q.partial;
  return collision_probability_quadrature(q, half_length);
}

/// 1 / max(|p - mean|, min_distance)^2: the distance-to-obstacle integrand (centre distance; the floor keeps it
/// finite where the centres meet, which is a collision anyway).
template <class L>
FASTFRENET_HD inline L inverse_squared_distance(L x, L y, const ObstaclePoint<lane_value_t<L>>& o, L min_distance) {
  const L dx = broadcast<L>(o.x) - x, dy = broadcast<L>(o.y) - y;
  return broadcast<L>(lane_value_t<L>(1)) / max(fmadd(dx, dx, dy * dy), min_distance * min_distance);
}

/// 1 / max(d_M, min_distance), d_M = sqrt((p - mean)^T cov^-1 (p - mean)): the Mahalanobis integrand.
template <class L>
FASTFRENET_HD inline L inverse_mahalanobis(L x, L y, const ObstaclePoint<lane_value_t<L>>& o, L min_distance) {
  using T = lane_value_t<L>;
  const L dx = broadcast<L>(o.x) - x, dy = broadcast<L>(o.y) - y;
  const L q = fmadd(broadcast<L>(o.inv_xx) * dx, dx,
                    fmadd(broadcast<L>(T(2) * o.inv_xy) * dx, dy, broadcast<L>(o.inv_yy) * dy * dy));
  return broadcast<L>(T(1)) / max(sqrt_lanes(max(q, broadcast<L>(T(0)))), min_distance);
}

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET
