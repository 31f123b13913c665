#include "fastfrenet/motion/sampling.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <type_traits>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/polynomial.hpp"

namespace fastfrenet::planner {
namespace {

using kernels::scalar::Coefficients;
using kernels::scalar::evaluate_polynomial;
using kernels::scalar::quartic_coefficients;
using kernels::scalar::quintic_coefficients;

using kernels::kMinArcLength;
constexpr double kMinSpeed = kernels::kMinSpeedForArcDerivatives;

void require(bool ok, const std::string& message) {
  if (!ok) throw InvalidInput("sampling: " + message);
}

/// Literal messages: no string is built unless the check fails (these run every cycle).
void require(bool ok, const char* message) {
  if (!ok) throw InvalidInput(std::string("sampling: ") + message);
}

/// Lazy variant for loops: the message is only built on failure.
template <class F>
  requires std::is_invocable_r_v<std::string, F>
void require(bool ok, F&& message) {
  if (!ok) throw InvalidInput("sampling: " + message());
}

std::string str(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// numpy.linspace(a, b, n)
std::vector<double> linspace(double a, double b, std::size_t n) {
  std::vector<double> v(n);
  if (n == 1) {
    v[0] = a;
    return v;
  }
  const double step = (b - a) / static_cast<double>(n - 1);
  for (std::size_t i = 0; i < n; ++i) v[i] = a + static_cast<double>(i) * step;
  v[n - 1] = b;
  return v;
}

/// Sorted set union with `extra` (values closer than 1e-9 merge).
std::vector<double> with_current(std::vector<double> v, double extra) {
  v.push_back(extra);
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end(), [](double a, double b) { return std::abs(a - b) <= 1e-9; }), v.end());
  return v;
}

std::vector<double> time_samples(int level, const SamplingSettings& st) {
  const double step = static_cast<double>(static_cast<long>((1.0 / (level + 1)) / st.dt)) * st.dt;
  std::vector<double> t;
  if (step > 0.0) {  // numpy.arange(t_min, T + dt, step)
    const double stop = st.horizon + st.dt;
    const auto count = static_cast<long>(std::ceil((stop - st.t_min) / step));
    for (long k = 0; k < count; ++k) {
      const double tk = std::round((st.t_min + static_cast<double>(k) * step) * 100.0) / 100.0;
      // arange may pass T when dt does not divide into the horizon's last step (dt = 0.25: 3.1 > 3): such samples
      // would end after the horizon, so they are dropped (T itself is always a sample).
      if (tk <= st.horizon + kernels::kTimeEps) t.push_back(tk);
    }
  }
  return with_current(std::move(t), st.horizon);
}

void validate_state(const kernels::FrenetState& s) {
  require_finite(s.s, "initial state s");
  require_finite(s.s_dot, "initial state s_dot");
  require_finite(s.s_ddot, "initial state s_ddot");
  require_finite(s.d, "initial state d");
  require_finite(s.d_dot, "initial state d_dot");
  require_finite(s.d_ddot, "initial state d_ddot");
  require_finite(s.d_s, "initial state d_s");
  require_finite(s.d_ss, "initial state d_ss");
  require(s.s_dot >= 0.0, [&] { return "initial s_dot must be >= 0 (driving backwards is not sampled), got " + str(s.s_dot); });
}

void validate_settings(const SamplingSettings& st) {
  require(std::isfinite(st.dt) && st.dt > 0.0, [&] { return "dt must be > 0, got " + str(st.dt); });
  require(std::isfinite(st.horizon) && st.horizon > 0.0, [&] { return "horizon must be > 0, got " + str(st.horizon); });
  require(std::isfinite(st.t_min) && st.t_min > 0.0 && st.t_min <= st.horizon,
          [&] { return "t_min must be in (0, horizon], got " + str(st.t_min); });
  require(std::isfinite(st.d_min) && std::isfinite(st.d_max) && st.d_min <= st.d_max, "d_min must be <= d_max");
  require(std::isfinite(st.low_velocity_threshold) && st.low_velocity_threshold >= 0.0,
          "low_velocity_threshold must be >= 0");
  require(std::isfinite(st.low_velocity_min_arc_length) && st.low_velocity_min_arc_length >= 0.0,
          "low_velocity_min_arc_length must be >= 0");
}

/// Longitudinal motion of one group.
struct Longitudinal {
  Coefficients<double> c;
  double s1, v1, a1;
};

Longitudinal longitudinal(const kernels::FrenetState& x0, LongitudinalMode mode, double t1, double s1, double v1,
                          double a1) {
  Longitudinal l;
  if (mode == LongitudinalMode::velocity) {
    l.c = quartic_coefficients(x0.s, x0.s_dot, x0.s_ddot, v1, a1, t1);
    l.s1 = evaluate_polynomial(l.c, t1).p;
  } else {
    l.c = quintic_coefficients(x0.s, x0.s_dot, x0.s_ddot, s1, v1, a1, t1);
    l.s1 = s1;
  }
  l.v1 = v1;
  l.a1 = a1;
  return l;
}

void set_group(soa::TrajectoryBatch& b, std::size_t g, const Longitudinal& lon, double t1, bool arc_mode,
               double s0, double min_arc) {
  b.group_t1[g] = t1;
  for (int k = 0; k < 6; ++k) b.group_lon[k][g] = lon.c[k];
  b.group_s1[g] = lon.s1, b.group_v1[g] = lon.v1, b.group_a1[g] = lon.a1;
  b.group_mode[g] = static_cast<std::uint8_t>(arc_mode ? soa::LateralMode::arc_length : soa::LateralMode::time);
  // Arc-length mode: the lateral move spans at least min_arc metres, even where the trajectory covers less.
  b.group_u1[g] = arc_mode ? std::max(lon.s1 - s0, min_arc) : t1;
}

/// Writes lateral slot l (c3..c5 and the end state; c0..c2 are the batch's lat_initial).
void set_lateral(soa::TrajectoryBatch& b, std::size_t l, const Coefficients<double>& c, double d1, double d1_u,
                 double d1_uu) {
  for (int k = 0; k < 3; ++k) b.lat[k][l] = c[k + 3];
  b.lat_d1[l] = d1, b.lat_d1_u[l] = d1_u, b.lat_d1_uu[l] = d1_uu;
}

/// Lateral polynomial to (d1, d1_u, d1_uu) over u1 (time or arc length).
Coefficients<double> lateral(const kernels::FrenetState& x0, bool arc_mode, double u1, double d1, double d1_u,
                             double d1_uu) {
  if (!arc_mode) return quintic_coefficients(x0.d, x0.d_dot, x0.d_ddot, d1, d1_u, d1_uu, u1);
  if (u1 < kMinArcLength) return {x0.d, 0.0, 0.0, 0.0, 0.0, 0.0};  // the kernel flags lanes that must move
  return quintic_coefficients(x0.d, x0.d_s, x0.d_ss, d1, d1_u, d1_uu, u1);
}

/// c0..c2 of every lateral polynomial of the batch (what quintic_coefficients puts there).
std::array<double, 3> lateral_initial(const kernels::FrenetState& x0, bool arc_mode) {
  return arc_mode ? std::array<double, 3>{x0.d, x0.d_s, 0.5 * x0.d_ss}
                  : std::array<double, 3>{x0.d, x0.d_dot, 0.5 * x0.d_ddot};
}

/// Whether a group's lateral polynomial is in arc length: the ego is slow (below low_velocity_threshold), or the
/// group ends slow and low_velocity_end_in_arc_length is set (in time, a lateral move that ends where the ego
/// stops has a path curvature that grows without bound there: d_ss = (d_tt - d_s s_ddot) / s_dot^2).
bool arc_length_mode(const kernels::FrenetState& x0, double v1, const SamplingSettings& st) {
  return x0.s_dot < st.low_velocity_threshold || (st.low_velocity_end_in_arc_length && v1 < st.low_velocity_threshold);
}

/// Padding lateral slots of a run of `count` lanes from `begin` copy its first lane, so the kernel evaluates
/// harmless, finite values there.
void pad_lateral(soa::TrajectoryBatch& b, std::size_t begin, std::size_t count) {
  for (std::size_t l = begin + count; l < begin + soa::pad_to_lanes(count); ++l) {
    for (int k = 0; k < 3; ++k) b.lat[k][l] = b.lat[k][begin];
    b.lat_d1[l] = b.lat_d1[begin], b.lat_d1_u[l] = b.lat_d1_u[begin], b.lat_d1_uu[l] = b.lat_d1_uu[begin];
  }
}

}  // namespace

std::size_t samples_per_level(int level) {
  require(level >= 0 && level <= 12, [&] { return "sampling level must be in [0, 12], got " + std::to_string(level); });
  return (std::size_t{1} << (level + 1)) + 1;
}

SamplingGrid reference_grid(int level, const kernels::FrenetState& x0, const SamplingSettings& st) {
  validate_state(x0);
  validate_settings(st);
  const std::size_t n = samples_per_level(level);
  SamplingGrid g;
  g.t1 = time_samples(level, st);
  const double v_lo = std::max(0.001, x0.s_dot - st.a_max * st.horizon);
  const double v_hi = std::min({x0.s_dot + st.a_max / 6.0 * st.horizon, st.v_cap, st.v_max});
  g.lon = with_current(linspace(v_lo, v_hi, n), x0.s_dot);
  g.d1 = with_current(linspace(st.d_min, st.d_max, n), x0.d);
  g.mode = LongitudinalMode::velocity;
  return g;
}

SamplingGrid position_grid(int level, const kernels::FrenetState& x0, const SamplingSettings& st,
                           double end_velocity) {
  SamplingGrid g = reference_grid(level, x0, st);
  require_finite(end_velocity, "end velocity of position sampling");
  const double v_hi = std::min({x0.s_dot + st.a_max / 6.0 * st.horizon, st.v_cap, st.v_max});
  std::vector<double> s1 = linspace(x0.s, x0.s + v_hi * st.horizon, samples_per_level(level));
  g.lon = with_current(std::move(s1), x0.s + x0.s_dot * st.horizon);
  g.mode = LongitudinalMode::position;
  g.end_velocity = end_velocity;
  return g;
}

void fill_batch(const SamplingGrid& grid, const kernels::FrenetState& x0, const SamplingSettings& st,
                soa::TrajectoryBatch& b) {
  validate_state(x0);
  validate_settings(st);
  require(grid.size() > 0, [&] {
    return "the sampling grid is empty (t1: " + std::to_string(grid.t1.size()) + ", lon: " +
           std::to_string(grid.lon.size()) + ", d1: " + std::to_string(grid.d1.size()) + ")";
  });
  for (double t : grid.t1)
    require(std::isfinite(t) && t > 0.0 && t <= st.horizon + 1e-9,
            [&] { return "t1 must be in (0, T = " + str(st.horizon) + "], got " + str(t); });
  for (double v : grid.lon) require(std::isfinite(v), "longitudinal sample is not finite");
  for (double d : grid.d1) require(std::isfinite(d), "lateral sample is not finite");
  if (grid.mode == LongitudinalMode::velocity)
    for (double v : grid.lon) require(v >= 0.0, [&] { return "end velocity must be >= 0, got " + str(v); });

  const std::size_t nd = grid.d1.size();
  b.s0 = x0.s;
  b.lat_initial = lateral_initial(x0, false);
  b.lat_initial_arc = lateral_initial(x0, true);
  const std::vector<std::uint32_t> layout(grid.t1.size() * grid.lon.size(), static_cast<std::uint32_t>(nd));
  b.assign_layout(layout);
  // A group's lateral mode follows from its end speed, which the grid gives: the sampled one (velocity mode) or
  // the common one (position mode).
  auto end_speed = [&](std::size_t il) { return grid.mode == LongitudinalMode::velocity ? grid.lon[il] : grid.end_velocity; };
  std::size_t arc_lon = 0;  // longitudinal samples whose groups are in arc length (at every t1)
  for (std::size_t il = 0; il < grid.lon.size(); ++il) arc_lon += arc_length_mode(x0, end_speed(il), st);
  const std::size_t arc_groups = arc_lon * grid.t1.size();
  // Time mode: a lateral polynomial depends on (t1, d1) only, so the groups of one t1 share one run of lateral
  // slots (first in the table). Arc-length mode: it depends on s(t1), so each group has its own (after them).
  const std::size_t run = soa::pad_to_lanes(nd);
  const std::size_t time_runs = arc_groups < layout.size() ? grid.t1.size() : 0;
  b.assign_lateral(run * (time_runs + arc_groups));
  std::uint32_t k = 0;
  std::size_t next_arc_run = time_runs;
  for (std::size_t it = 0; it < grid.t1.size(); ++it) {
    const double t1 = grid.t1[it];
    if (time_runs) {
      for (std::size_t id = 0; id < nd; ++id)
        set_lateral(b, it * run + id, lateral(x0, false, t1, grid.d1[id], 0.0, 0.0), grid.d1[id], 0.0, 0.0);
      pad_lateral(b, it * run, nd);
    }
    for (std::size_t il = 0; il < grid.lon.size(); ++il) {
      const std::size_t g = it * grid.lon.size() + il;
      const Longitudinal lon = grid.mode == LongitudinalMode::velocity
                                   ? longitudinal(x0, grid.mode, t1, 0.0, grid.lon[il], 0.0)
                                   : longitudinal(x0, grid.mode, t1, grid.lon[il], grid.end_velocity, 0.0);
      const bool arc = arc_length_mode(x0, end_speed(il), st);
      set_group(b, g, lon, t1, arc, x0.s, st.low_velocity_min_arc_length);
      b.group_time_index[g] = static_cast<std::uint32_t>(it);
      b.group_lon_index[g] = static_cast<std::uint32_t>(il);
      const std::size_t begin = b.group_slot_begin[g];
      const std::size_t lateral_begin = arc ? run * next_arc_run++ : it * run;
      b.group_lateral_begin[g] = static_cast<std::uint32_t>(lateral_begin);
      if (arc) {
        for (std::size_t id = 0; id < nd; ++id)
          set_lateral(b, lateral_begin + id, lateral(x0, true, b.group_u1[g], grid.d1[id], 0.0, 0.0), grid.d1[id],
                      0.0, 0.0);
        pad_lateral(b, lateral_begin, nd);
      }
      for (std::size_t id = 0; id < nd; ++id) {
        b.slot_lat_index[begin + id] = static_cast<std::uint32_t>(id);
        b.slot_trajectory[begin + id] = k++;
      }
    }
  }
  b.trajectory_count = k;
}

void fill_batch(std::span<const EndState> ends, const kernels::FrenetState& x0, const SamplingSettings& st,
                soa::TrajectoryBatch& b) {
  validate_state(x0);
  validate_settings(st);
  require(!ends.empty(), "no end states given (zero samples)");
  using Key = std::tuple<double, int, double, double, double>;
  std::map<Key, std::size_t> group_of;
  std::vector<std::vector<std::uint32_t>> members;
  for (std::size_t i = 0; i < ends.size(); ++i) {
    const EndState& e = ends[i];
    const auto where = [i] { return "end state " + std::to_string(i) + ": "; };
    require(std::isfinite(e.t1) && e.t1 > 0.0 && e.t1 <= st.horizon + 1e-9,
            [&] { return where() + "t1 must be in (0, T = " + str(st.horizon) + "], got " + str(e.t1); });
    require(std::isfinite(e.s1) && std::isfinite(e.v1) && std::isfinite(e.a1) && std::isfinite(e.d1) &&
                std::isfinite(e.d1_dot) && std::isfinite(e.d1_ddot),
            [&] { return where() + "a value is not finite"; });
    const Key key{e.t1, static_cast<int>(e.mode), e.mode == LongitudinalMode::position ? e.s1 : 0.0, e.v1, e.a1};
    auto [it, inserted] = group_of.try_emplace(key, members.size());
    if (inserted) members.emplace_back();
    members[it->second].push_back(static_cast<std::uint32_t>(i));
  }
  b.s0 = x0.s;
  b.lat_initial = lateral_initial(x0, false);
  b.lat_initial_arc = lateral_initial(x0, true);
  std::vector<std::uint32_t> layout;
  for (const auto& m : members) layout.push_back(static_cast<std::uint32_t>(m.size()));
  b.assign_layout(layout);
  b.assign_lateral(b.slot_size());  // one run of lateral slots per group, at the group's own slots
  for (std::size_t g = 0; g < members.size(); ++g) {
    const auto& m = members[g];
    const EndState& e0 = ends[m.front()];
    const Longitudinal lon = longitudinal(x0, e0.mode, e0.t1, e0.s1, e0.v1, e0.a1);
    const bool arc_mode = arc_length_mode(x0, lon.v1, st);
    set_group(b, g, lon, e0.t1, arc_mode, x0.s, st.low_velocity_min_arc_length);
    b.group_time_index[g] = b.group_lon_index[g] = static_cast<std::uint32_t>(g);
    const std::size_t begin = b.group_slot_begin[g];
    b.group_lateral_begin[g] = static_cast<std::uint32_t>(begin);
    for (std::size_t j = 0; j < m.size(); ++j) {
      const EndState& e = ends[m[j]];
      double du = e.d1_dot, duu = e.d1_ddot;
      if (arc_mode) {  // time derivatives -> arc-length derivatives at the end state
        du = e.v1 > kMinSpeed ? e.d1_dot / e.v1 : 0.0;
        duu = e.v1 > kMinSpeed ? (e.d1_ddot - du * e.a1) / (e.v1 * e.v1) : 0.0;
      }
      set_lateral(b, begin + j, lateral(x0, arc_mode, b.group_u1[g], e.d1, du, duu), e.d1, du, duu);
      b.slot_lat_index[begin + j] = m[j];
      b.slot_trajectory[begin + j] = m[j];
    }
    pad_lateral(b, begin, m.size());
  }
  b.trajectory_count = ends.size();
}

std::vector<EndState> parse_sampling_matrix(std::string_view text, kernels::FrenetState& initial) {
  std::vector<EndState> out;
  std::istringstream in{std::string(text)};
  std::string line;
  std::size_t line_no = 0;
  double first[6] = {};
  while (std::getline(in, line)) {
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream row(line);
    std::vector<double> v;
    std::string tok;
    while (row >> tok) {
      std::size_t used = 0;
      double x = 0.0;
      try {
        x = std::stod(tok, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      require(used == tok.size(),
              [&] { return "sampling matrix line " + std::to_string(line_no) + ": '" + tok + "' is not a number"; });
      require(std::isfinite(x),
              [&] { return "sampling matrix line " + std::to_string(line_no) + ": value is not finite"; });
      v.push_back(x);
    }
    if (v.empty()) continue;
    require(v.size() == 13, "sampling matrix line " + std::to_string(line_no) + ": expected 13 columns "
                            "(t0 t1 s0 ss0 sss0 ss1 sss1 d0 dd0 ddd0 d1 dd1 ddd1), got " + std::to_string(v.size()));
    require(v[0] == 0.0, "sampling matrix line " + std::to_string(line_no) + ": t0 must be 0, got " + str(v[0]));
    const double init[6] = {v[2], v[3], v[4], v[7], v[8], v[9]};
    if (out.empty()) {
      std::copy(init, init + 6, first);
    } else {
      for (int k = 0; k < 6; ++k)
        require(std::abs(init[k] - first[k]) <= 1e-9, "sampling matrix line " + std::to_string(line_no) +
                                                          ": initial state differs from the first row");
    }
    EndState e;
    e.t1 = v[1];
    e.mode = LongitudinalMode::velocity;
    e.v1 = v[5], e.a1 = v[6];
    e.d1 = v[10], e.d1_dot = v[11], e.d1_ddot = v[12];
    out.push_back(e);
  }
  require(!out.empty(), "sampling matrix has no rows");
  initial = kernels::FrenetState{};
  initial.s = first[0], initial.s_dot = first[1], initial.s_ddot = first[2];
  initial.d = first[3], initial.d_dot = first[4], initial.d_ddot = first[5];
  if (initial.s_dot > kMinSpeed) {
    initial.d_s = initial.d_dot / initial.s_dot;
    initial.d_ss = (initial.d_ddot - initial.d_s * initial.s_ddot) / (initial.s_dot * initial.s_dot);
  }
  return out;
}

}  // namespace fastfrenet::planner
