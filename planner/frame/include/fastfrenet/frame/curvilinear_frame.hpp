#pragma once
/// \file
/// CurvilinearFrame: the Frenet frame of a reference path. Projection of Cartesian points to (s, d), the inverse
/// map, and the full state conversion (Werling) in both directions, which starts every planning cycle.

#include <span>
#include <utility>
#include <vector>

#include "fastfrenet/frame/reference_path.hpp"
#include "fastfrenet/kernels/types.hpp"

namespace fastfrenet::planner {

/// A vehicle state in Cartesian coordinates (centre point of the path the planner plans for).
struct CartesianState {
  double x = 0.0, y = 0.0;
  double heading = 0.0;       ///< rad
  double velocity = 0.0;      ///< m/s, along the heading (>= 0)
  double acceleration = 0.0;  ///< m/s^2, tangential
  double curvature = 0.0;     ///< 1/m, of the driven path
};

/// Result of projecting a point onto the frame.
struct Projection {
  double s = 0.0;  ///< arc length of the foot point
  double d = 0.0;  ///< signed lateral offset, positive to the left of the reference direction
  /// The foot point lies inside the frame (path plus extensions). False when the point is before the start or
  /// after the end of the frame: s, d are then those of the nearest frame end and must not be used as coordinates.
  bool in_range = false;
  /// Another foot point is (nearly) as close, or the point lies at or beyond the centre of curvature
  /// (1 - kappa d <= 1e-3): the coordinates are valid for the returned branch, but the frame is not one-to-one here.
  bool ambiguous = false;
};

class CurvilinearFrame {
 public:
  struct Options {
    /// Straight extension beyond each end of the path (m), so that trajectories near the end of a route stay
    /// defined; at most kMaxExtension. Queries beyond the extensions are out of range, never clamped.
    double extension = 30.0;
    /// Half-width (m) of the windowed search around a previous s.
    double search_window = 5.0;
    /// Two foot points whose distances differ by less than this (m) make a projection ambiguous.
    double ambiguity_tolerance = 1e-3;
  };
  static constexpr double kMaxExtension = 200.0;

  /// Builds the frame of `path` (throws InvalidInput for bad options).
  explicit CurvilinearFrame(const ReferencePath& path);
  CurvilinearFrame(const ReferencePath& path, Options options);

  /// The extended path (what the kernels see) and its arc-length range [s_min, s_max].
  const ReferencePath& path() const noexcept { return path_; }
  kernels::ReferencePathView view() const noexcept { return path_.view(); }
  double s_min() const noexcept { return path_.s_begin(); }
  double s_max() const noexcept { return path_.s_end(); }
  /// The arc-length range of the path without its extensions.
  double path_begin() const noexcept { return path_begin_; }
  double path_end() const noexcept { return path_end_; }

  /// (s, d) -> (x, y): the reference point at s plus d times the unit normal. Throws InvalidInput when s is outside
  /// [s_min, s_max] or not finite.
  Point2 to_cartesian(double s, double d) const;

  /// Nearest foot point of q over the whole frame (O(knots)). Throws InvalidInput for non-finite q.
  Projection project(Point2 q) const;
  /// Nearest foot point near s_hint: within two knot spacings first, then within search_window, then over the whole
  /// frame. With a hint, the branch continuous with the hint wins and ambiguity is judged within the window searched.
  Projection project(Point2 q, double s_hint) const;
  /// Projects many points; each search starts at the previous result (points along a trajectory or prediction).
  void project(std::span<const Point2> points, std::span<Projection> out) const;

  /// Cartesian state -> Frenet state (s, s_dot, s_ddot, d, d_dot, d_ddot, d_s, d_ss) by the Werling relations.
  /// Throws InvalidInput when the state is not finite, projects outside the frame, lies beyond the centre of
  /// curvature, or heads more than 90 degrees away from the reference direction. Valid down to v = 0.
  kernels::FrenetState to_frenet(const CartesianState& c) const;
  kernels::FrenetState to_frenet(const CartesianState& c, double s_hint) const;
  /// Frenet state -> Cartesian state, from (s, s_dot, s_ddot, d, d_s, d_ss): the same transform as the trajectory
  /// kernel (kernels/frenet_to_cartesian.hpp). Throws InvalidInput when s is outside the frame or not finite.
  CartesianState to_cartesian(const kernels::FrenetState& f) const;

 private:
  Projection project_range(Point2 q, std::size_t k_begin, std::size_t k_end) const;
  /// Newton's method from s_start, accepted only where the foot-point equation is provably monotone over the
  /// segments [k_begin, k_end) (then it has the unique root the knot scan would find); false otherwise.
  bool project_newton(Point2 q, double s_start, std::size_t k_begin, std::size_t k_end, Projection& out) const;
  /// (q - p_k) . t_k at knot k: positive while the foot point of q lies after knot k (locally).
  double knot_offset(Point2 q, std::size_t k) const;
  /// Segments [k_begin, k_end) covering [s - half_width, s + half_width] within the frame.
  std::pair<std::size_t, std::size_t> segment_range(double s, double half_width) const;
  kernels::FrenetState to_frenet(const CartesianState& c, const Projection& p) const;

  ReferencePath path_;
  Options options_;
  double path_begin_ = 0.0, path_end_ = 0.0;
  std::vector<double> knot_cos_, knot_sin_;  ///< cos, sin of the heading at each knot
  /// Per segment, an upper bound of |kappa| on it (the coefficient magnitudes of kappa(sigma) summed).
  std::vector<double> kappa_bound_;
};

}  // namespace fastfrenet::planner
