#pragma once
/// \file
/// Sampling of end states (paper, Table "Sampling matrix") and filling a TrajectoryBatch with closed-form
/// polynomial coefficients.

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "fastfrenet/kernels/types.hpp"
#include "fastfrenet/soa/trajectory_batch.hpp"

namespace fastfrenet::planner {

enum class LongitudinalMode : std::uint8_t {
  velocity,  ///< quartic s(t), end velocity sampled (velocity keeping)
  position,  ///< quintic s(t), end position sampled (s-sampling), end velocity given
};

/// Sampling configuration (the peer's planning.yaml defaults).
struct SamplingSettings {
  double dt = 0.1;
  double horizon = 3.0;       ///< T: every trajectory is extended to it
  double t_min = 1.1;
  double d_min = -3.0, d_max = 3.0;
  double a_max = 11.5;        ///< bounds the velocity samples
  double v_max = 50.8;        ///< vehicle maximum speed
  double v_cap = 36.0;        ///< absolute cap of sampled speeds (peer)
  double low_velocity_threshold = 2.0;  ///< below this s_dot the lateral polynomial is in arc length
  /// m: in arc-length mode the lateral polynomial spans at least this arc length, even where the trajectory covers
  /// less (the peer: 0, the covered length; a standstill start at an angle to its lane then needs an impossible
  /// curvature within centimetres). PlannerConfig::defaults() sets 10 m.
  double low_velocity_min_arc_length = 0.0;
  /// Groups that end below low_velocity_threshold (stopping) use the arc-length lateral mode as well, whatever the
  /// initial speed (the peer: false, one mode per batch from the initial speed). PlannerConfig::defaults() sets it.
  bool low_velocity_end_in_arc_length = false;
};

/// A sampling grid: every (t1, lon, d1) combination is one trajectory.
struct SamplingGrid {
  std::vector<double> t1;   ///< end times, each in (0, T]
  std::vector<double> lon;  ///< end velocities (velocity mode) or end positions s1 (position mode)
  std::vector<double> d1;   ///< lateral end offsets
  LongitudinalMode mode = LongitudinalMode::velocity;
  double end_velocity = 0.0;  ///< position mode: s_dot(t1)
  std::size_t size() const noexcept { return t1.size() * lon.size() * d1.size(); }
};

/// Samples per level: n_L = 3, 5, 9, 17, 33, 65 for level 0..5 (2^(L+1) + 1).
std::size_t samples_per_level(int level);

/// The sampling grid of the paper / reference workload (../docs/benchmarks.md) at `level` (0..5 or more):
/// t1 = round(arange(t_min, T + dt, step), 2) with step = int((1/(L+1))/dt) dt (values above T dropped: they occur
/// when dt does not divide the horizon's last step), plus T;
/// v1 = linspace(max(0.001, v0 - a_max T), min(v0 + a_max/6 T, v_cap, v_max), n_L) plus v0;
/// d1 = linspace(d_min, d_max, n_L) plus d0 (the "current" values clip the grid to the state). Duplicates merge.
SamplingGrid reference_grid(int level, const kernels::FrenetState& state, const SamplingSettings& settings);

/// Position (s-)sampling at `level`: s1 = s0 + linspace(0, v_hi T, n_L) plus s0 + v0 T, with end velocity
/// `end_velocity`; t1 and d1 as reference_grid.
SamplingGrid position_grid(int level, const kernels::FrenetState& state, const SamplingSettings& settings,
                           double end_velocity);

/// A caller-supplied end state (one trajectory).
struct EndState {
  double t1 = 0.0;
  LongitudinalMode mode = LongitudinalMode::velocity;
  double s1 = 0.0;  ///< position mode only
  double v1 = 0.0, a1 = 0.0;
  double d1 = 0.0, d1_dot = 0.0, d1_ddot = 0.0;  ///< time derivatives (converted in low-velocity mode)
};

/// Fills `batch` with every grid combination: groups are (t1, lon) pairs in grid order, lanes the d1 values.
/// Throws InvalidInput for empty grids, non-finite values, t1 outside (0, T], or a non-finite state.
void fill_batch(const SamplingGrid& grid, const kernels::FrenetState& state, const SamplingSettings& settings,
                soa::TrajectoryBatch& batch);

/// Fills `batch` with caller end states; trajectory k of the batch is end_states[k]. End states sharing the same
/// longitudinal motion form one group (lanes), in first-appearance order.
void fill_batch(std::span<const EndState> end_states, const kernels::FrenetState& state,
                const SamplingSettings& settings, soa::TrajectoryBatch& batch);

/// Parses the peer's 13-column sampling matrix (CSV or whitespace separated, '#' comments):
/// t0, t1, s0, ss0, sss0, ss1, sss1, d0, dd0, ddd0, d1, dd1, ddd1 (velocity mode). All rows must share the
/// initial state, which is returned in `initial` (s, s_dot, s_ddot, d, d_dot, d_ddot; t0 must be 0).
std::vector<EndState> parse_sampling_matrix(std::string_view text, kernels::FrenetState& initial);

}  // namespace fastfrenet::planner
