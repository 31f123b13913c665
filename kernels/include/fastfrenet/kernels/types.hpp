#pragma once
/// \file
/// Plain inputs of the trajectory kernel: reference-path tables, initial Frenet state, limits, weights, settings.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "fastfrenet/soa/schema.hpp"

namespace fastfrenet::kernels {

/// One segment [s_k, s_k + h] of a reference path, as polynomials in sigma = s - s_k:
/// theta(sigma) is the quintic Hermite interpolant of (theta, kappa, kappa') at both knots, so heading, curvature and
/// curvature derivative are exactly consistent (kappa = dtheta/ds, kappa' = dkappa/ds); x, y are cubic Hermite
/// interpolants with the knot tangents (cos theta, sin theta).
struct PathSegment {
  double theta[6];
  double x[4];
  double y[4];
  double cos0, sin0;  ///< cos and sin of theta at the segment start.
  /// theta's first and second derivative as polynomials in u (kappa = theta', dkappa = theta''): derived from
  /// theta by set_derivative_coefficients, so the lookup at every profile point saves their seven products.
  double kappa[5], dkappa[4];
};

/// Fills seg.kappa and seg.dkappa from seg.theta (every producer of PathSegments calls it after setting theta).
inline void set_derivative_coefficients(PathSegment& seg) {
  const double* c = seg.theta;
  seg.kappa[0] = c[1], seg.kappa[1] = 2 * c[2], seg.kappa[2] = 3 * c[3], seg.kappa[3] = 4 * c[4], seg.kappa[4] = 5 * c[5];
  seg.dkappa[0] = 2 * c[2], seg.dkappa[1] = 6 * c[3], seg.dkappa[2] = 12 * c[4], seg.dkappa[3] = 20 * c[5];
}

/// Read-only view of a reference path with uniform knot spacing h (planner::ReferencePath owns one).
struct ReferencePathView {
  std::span<const PathSegment> segments;
  double spacing = 0.0;      ///< h
  double inv_spacing = 0.0;  ///< 1 / h
  double length = 0.0;       ///< segments.size() * h
  double s_begin = 0.0;      ///< arc length of the first knot; valid arc lengths are [s_begin, s_begin + length]
};

/// State at the start of a planning cycle in the Frenet frame. Time derivatives; in low-velocity mode the arc-length
/// derivatives d_s = dd/ds and d_ss = d^2d/ds^2 are used for the lateral polynomial instead of d_dot, d_ddot.
struct FrenetState {
  double s = 0.0, s_dot = 0.0, s_ddot = 0.0;
  double d = 0.0, d_dot = 0.0, d_ddot = 0.0;
  double d_s = 0.0, d_ss = 0.0;
};

/// Kinematic limits of the feasibility checks (derive them from vehicle parameters with planner::kinematic_limits).
struct KinematicLimits {
  double a_max = 11.5;            ///< m/s^2
  double v_switch = 7.319;        ///< m/s; above it a_permissible = a_max v_switch / v.
  double kappa_max = 0.2;         ///< 1/m, tan(delta_max) / wheelbase.
  double kappa_dot_max = 0.4;     ///< 1/(m s)
};

/// The form of the velocity-offset term (docs/math.md).
enum class VelocityOffsetForm : std::uint8_t {
  /// int_0^T |v - v_des| dt + (v(T) - v_des)^2: FastFrenet's.
  integral = 0,
  /// sqrt(sum over the last floor(points / 2) points of (v_i - v_des)^2) + (v(T) - v_des)^2: the definition of the
  /// frenetix 0.1.3 core, whose weights Frenetix-Motion-Planner's defaults are tuned to (fastfrenet.frenetix uses it
  /// for CalculateVelocityOffsetCost's three-argument form).
  frenetix_tail_norm = 1,
};

/// Weights of the cost terms (index = soa::CostTerm), the desired velocity of the velocity-offset term and the
/// lateral offset the distance-to-reference term measures from.
struct CostWeights {
  std::array<double, soa::kNumCostTerms> weight{};
  double desired_velocity = 0.0;
  VelocityOffsetForm velocity_offset_form = VelocityOffsetForm::integral;
  /// m: distance_to_reference integrates (d - desired_offset)^2; 0 keeps the reference path itself. The closed
  /// loop sets it to steer into a goal region beside the reference.
  double desired_offset = 0.0;
  double& operator[](soa::CostTerm t) noexcept { return weight[static_cast<std::size_t>(t)]; }
  double operator[](soa::CostTerm t) const noexcept { return weight[static_cast<std::size_t>(t)]; }
};

/// The time grid: points t_i = i * dt, i = 0 .. points - 1; the horizon is T = (points - 1) * dt.
struct TimeGrid {
  double dt = 0.1;
  std::size_t points = 31;
  double horizon() const noexcept { return dt * static_cast<double>(points - 1); }
};

/// Below this speed, d_s = d_dot / s_dot is taken as 0 (the frame is stationary).
inline constexpr double kMinSpeedForArcDerivatives = 1e-3;
/// 1 - kappa_r d must stay above this (the point would be at or beyond the reference's centre of curvature).
inline constexpr double kMinOneKrD = 1e-3;
/// Time tolerance when matching t1 to a grid point.
inline constexpr double kTimeEps = 1e-9;
/// Arc lengths below this cannot carry a lateral move in low-velocity mode (the sampler writes a constant lateral
/// polynomial, and the kernel flags the lanes that ask for a move).
inline constexpr double kMinArcLength = 1e-6;

/// Largest number of points per trajectory a kernel accepts (per-group scratch lives on the stack): 25.5 s at 0.1 s.
inline constexpr std::size_t kMaxPoints = 256;

struct EvaluationSettings {
  TimeGrid grid;
  KinematicLimits limits;
  CostWeights weights;
  bool check_whole_horizon = false;  ///< Checks run over [0, t1] by default (as the peer), or over [0, T].
  /// Two neighbouring groups of at most half a vector of trajectories each (same t1, time mode) share one vector
  /// of lanes: half the vectors for small batches (level 0). The results are identical; off only to compare.
  bool pair_small_groups = true;
  /// Run two vectors of lanes as one (Twin in twin_lanes.hpp: more independent work per point for the CPU) where
  /// a group fills both; AVX2 float only. The results are bit-identical either way (off: for tests and A/B).
  bool twin_vectors = true;
};

enum class Precision : std::uint8_t { float32, float64 };
/// `best`: the widest ISA this CPU runs (best_isa()), resolved each time a kernel is chosen.
enum class Isa : std::uint8_t { scalar, avx2, avx512, best };

/// Which implementation evaluates: the scalar reference (Isa::scalar, Precision::float64) or a SIMD backend. The
/// default, Backend{}, runs on every CPU: float on the best ISA available.
struct Backend {
  Precision precision = Precision::float32;
  Isa isa = Isa::best;
};

/// CollisionScreenDisks::inner_prev of a disk with no counterpart at the step before.
inline constexpr std::uint32_t kNoPreviousDisk = ~std::uint32_t{0};

}  // namespace fastfrenet::kernels
