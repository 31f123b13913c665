#include "fastfrenet/frame/curvilinear_frame.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/frenet_to_cartesian.hpp"
#include "fastfrenet/kernels/path_lookup.hpp"

namespace fastfrenet::planner {
namespace {

using kernels::scalar::ReferenceSample;
using kernels::scalar::sample_reference;

std::string str(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void require(bool ok, const char* message) {
  if (!ok) throw InvalidInput(std::string("curvilinear frame: ") + message);
}

/// Messages with values are built only on failure (these checks run per query).
template <class F>
  requires std::is_invocable_r_v<std::string, F>
void require(bool ok, F&& message) {
  if (!ok) throw InvalidInput("curvilinear frame: " + message());
}

/// g(s) = (q - p(s)) . t(s): zero at a foot point, decreasing through zero at a local distance minimum.
struct FootEquation {
  const kernels::ReferencePathView& view;
  Point2 q;
  double value(double s, ReferenceSample& r) const {
    r = sample_reference(view, s, true);
    return (q.x - r.x) * r.cos_theta + (q.y - r.y) * r.sin_theta;
  }
};

}  // namespace

CurvilinearFrame::CurvilinearFrame(const ReferencePath& path) : CurvilinearFrame(path, Options{}) {}

CurvilinearFrame::CurvilinearFrame(const ReferencePath& path, Options options) : options_(options) {
  require(std::isfinite(options.extension) && options.extension >= 0.0 && options.extension <= kMaxExtension, [&] { return std::string("extension must be in [0, " + str(kMaxExtension) + "] m, got " + str(options.extension)); });
  require(std::isfinite(options.search_window) && options.search_window > 0.0, "search_window must be > 0");
  require(std::isfinite(options.ambiguity_tolerance) && options.ambiguity_tolerance >= 0.0,
          "ambiguity_tolerance must be >= 0");
  path_begin_ = path.s_begin();
  path_end_ = path.s_end();
  path_ = path.extended(options.extension, options.extension);
  const kernels::ReferencePathView view = path_.view();
  const std::size_t knots = path_.knots();
  knot_cos_.resize(knots), knot_sin_.resize(knots);
  for (std::size_t k = 0; k + 1 < knots; ++k) knot_cos_[k] = view.segments[k].cos0, knot_sin_[k] = view.segments[k].sin0;
  knot_cos_.back() = std::cos(path_.theta().back()), knot_sin_.back() = std::sin(path_.theta().back());
  const double h = view.spacing;
  kappa_bound_.reserve(view.segments.size());
  for (const kernels::PathSegment& seg : view.segments) {
    const double* c = seg.theta;  // kappa(sigma) = c1 + 2 c2 sigma + 3 c3 sigma^2 + 4 c4 sigma^3 + 5 c5 sigma^4
    kappa_bound_.push_back(std::abs(c[1]) + h * (2 * std::abs(c[2]) +
                                                 h * (3 * std::abs(c[3]) + h * (4 * std::abs(c[4]) + h * 5 * std::abs(c[5])))));
  }
}

Point2 CurvilinearFrame::to_cartesian(double s, double d) const {
  require(std::isfinite(s) && std::isfinite(d), [&] { return std::string("(s, d) must be finite, got (" + str(s) + ", " + str(d) + ")"); });
  const ReferenceSample r = sample_reference(path_.view(), s, true);
  require(r.in_range, [&] { return std::string("s = " + str(s) + " is outside the frame [" + str(s_min()) + ", " + str(s_max()) + "]"); });
  return {r.x - d * r.sin_theta, r.y + d * r.cos_theta};
}

double CurvilinearFrame::knot_offset(Point2 q, std::size_t k) const {
  return (q.x - path_.x()[k]) * knot_cos_[k] + (q.y - path_.y()[k]) * knot_sin_[k];
}

Projection CurvilinearFrame::project_range(Point2 q, std::size_t k_begin, std::size_t k_end) const {
  // Knot values of g give the segments with a sign change + -> - (local minima of the distance); each is refined
  // by Newton's method on g, g'(s) = -p'(s).t(s) + kappa(s) (q - p(s)).n(s), which inverts to_cartesian exactly.
  const kernels::ReferencePathView view = path_.view();
  const FootEquation g{view, q};
  auto knot_g = [&](std::size_t k) { return knot_offset(q, k); };
  Projection best;
  double best_dist = std::numeric_limits<double>::infinity(), second_dist = best_dist;
  double g_prev = knot_g(k_begin);
  for (std::size_t k = k_begin; k < k_end; ++k) {
    const double g_next = knot_g(k + 1);
    if (g_prev >= 0.0 && g_next < 0.0) {
      const double s0 = view.s_begin + view.spacing * static_cast<double>(k);
      double lo = s0, hi = s0 + view.spacing;
      double s = lo + view.spacing * g_prev / (g_prev - g_next);  // secant start
      ReferenceSample r{};
      double d = 0.0;
      for (int it = 0; it < 30; ++it) {
        const double gv = g.value(s, r);
        d = (q.x - r.x) * (-r.sin_theta) + (q.y - r.y) * r.cos_theta;
        if (std::abs(gv) <= 1e-13 * (1.0 + std::abs(d)) || hi - lo <= 1e-13 * (1.0 + std::abs(s))) break;
        if (gv > 0.0) lo = s; else hi = s;
        const double slope = -(1.0 - r.kappa * d);  // p'(s).t(s) = 1 on the interpolant up to ~1e-9
        double next = slope < -1e-12 ? s - gv / slope : 0.5 * (lo + hi);
        if (!(next >= lo && next <= hi)) next = 0.5 * (lo + hi);  // keep Newton inside the bracket (inclusive:
                                                                   // the root may sit on a knot)
        if (next == s) break;
        s = next;
      }
      const double dist = std::abs(d);
      if (dist < best_dist) {
        second_dist = best_dist;
        best_dist = dist;
        best = {s, d, true, 1.0 - r.kappa * d <= kernels::kMinOneKrD};
      } else if (dist < second_dist) {
        second_dist = dist;
      }
    }
    g_prev = g_next;
  }
  if (best_dist < std::numeric_limits<double>::infinity() && second_dist - best_dist <= options_.ambiguity_tolerance)
    best.ambiguous = true;
  return best;
}

bool CurvilinearFrame::project_newton(Point2 q, double s_start, std::size_t k_begin, std::size_t k_end,
                                      Projection& out) const {
  // g'(s) = -p'.t + kappa(s) (q - p(s)).n(s), and |(q - p(s)).n| <= |d| + |s - s*| <= |d| + L over a range of
  // length L around the root s*: if kappa_max (|d| + L) <= 1/2 there, g' < -1/2 + 1e-9, so g has exactly one root in
  // the range (no second branch; 1 - kappa d >= 1/2), which is the one the knot scan of project_range finds.
  const kernels::ReferencePathView view = path_.view();
  const double lo = view.s_begin + view.spacing * static_cast<double>(k_begin);
  const double hi = view.s_begin + view.spacing * static_cast<double>(k_end);
  double s = std::clamp(s_start, lo, hi);
  const FootEquation g{view, q};
  ReferenceSample r{};
  // Stop once a step is below 1e-7 m: Newton's error after a step e is about |g''/2g'| e^2 = |g''| 1e-14 m here
  // (|g'| >= 1/2, and |g''| is of the order of kappa + |kappa'| |d|).
  constexpr double kStepTolerance = 1e-7;
  double d = 0.0, step = 1.0;
  // Two steps always (no data-dependent branch: consecutive points' solves overlap), more only if needed. The
  // slope and range tests are collected and judged at the end (a NaN would fail them too).
  bool ok = true;
  auto newton_step = [&] {
    s = std::clamp(s, lo, hi);  // keeps the lookups inside the tables; a root outside fails the test below
    const double gv = g.value(s, r);
    d = (q.x - r.x) * (-r.sin_theta) + (q.y - r.y) * r.cos_theta;
    const double slope = -(1.0 - r.kappa * d);
    ok &= slope < -0.25;  // else not in the monotone regime: the scan decides
    step = gv / slope;
    s -= step;
    ok &= s >= lo && s <= hi;  // else the root is not in this range
  };
  newton_step();
  newton_step();
  for (int it = 2; it < 6 && ok && std::abs(step) > kStepTolerance; ++it) newton_step();
  if (!ok || !(std::abs(step) <= kStepTolerance)) return false;
  double kappa_max = 0.0;
  for (std::size_t k = k_begin; k < k_end; ++k) kappa_max = std::max(kappa_max, kappa_bound_[k]);
  if (!(kappa_max * (std::abs(d) + 1e-6 + (hi - lo)) <= 0.5)) return false;
  out = {s, d, true, false};
  return true;
}

Projection CurvilinearFrame::project(Point2 q) const {
  require(std::isfinite(q.x) && std::isfinite(q.y), [&] { return std::string("point must be finite, got (" + str(q.x) + ", " + str(q.y) + ")"); });
  const std::size_t n = path_.knots() - 1;
  Projection p = project_range(q, 0, n);
  if (p.in_range) return p;
  // No interior foot point: q lies before the start or after the end of the frame.
  const double d0 = std::hypot(q.x - path_.x().front(), q.y - path_.y().front());
  const double d1 = std::hypot(q.x - path_.x().back(), q.y - path_.y().back());
  const bool at_start = d0 <= d1;
  const double s = at_start ? s_min() : s_max();
  const ReferenceSample r = sample_reference(path_.view(), s, true);
  return {s, (q.x - r.x) * (-r.sin_theta) + (q.y - r.y) * r.cos_theta, false, false};
}

std::pair<std::size_t, std::size_t> CurvilinearFrame::segment_range(double s, double half_width) const {
  const double h = path_.spacing();
  const std::size_t n = path_.knots() - 1;
  const double lo = std::clamp(s - half_width, s_min(), s_max());
  const double hi = std::clamp(s + half_width, s_min(), s_max());
  // lo, hi >= s_min: truncation is floor (std::floor and std::ceil are library calls without SSE4.1).
  const double inv_h = 1.0 / h;
  const auto k_begin = std::min(n - 1, static_cast<std::size_t>((lo - s_min()) * inv_h));
  const double end = (hi - s_min()) * inv_h;
  auto k_end = static_cast<std::size_t>(end);
  if (static_cast<double>(k_end) < end) ++k_end;
  return {k_begin, std::clamp(k_end, k_begin + 1, n)};
}

Projection CurvilinearFrame::project(Point2 q, double s_hint) const {
  require(std::isfinite(q.x) && std::isfinite(q.y),
          [&] { return "point must be finite, got (" + str(q.x) + ", " + str(q.y) + ")"; });
  require(std::isfinite(s_hint), "s_hint must be finite");
  const double h = path_.spacing();
  auto search = [&](double half_width) {
    const auto [k_begin, k_end] = segment_range(s_hint, half_width);
    return project_range(q, k_begin, k_end);
  };
  // Near the hint first (a tracked point moves little between queries), then the whole window, then everything.
  Projection p = search(std::min(2.0 * h, options_.search_window));
  if (!p.in_range) p = search(options_.search_window);
  return p.in_range ? p : project(q);
}

void CurvilinearFrame::project(std::span<const Point2> points, std::span<Projection> out) const {
  require(points.size() == out.size(), "project: output size differs from the number of points");
  for (std::size_t i = 0; i < points.size(); ++i)
    require(std::isfinite(points[i].x) && std::isfinite(points[i].y), [&] { return "point " + std::to_string(i) + " is not finite"; });
  // Pass 1 (sequential, cheap): walk the knots from the previous point's segment to the segment whose knot offsets
  // change sign + -> -, which gives each point a start value inside its foot segment. Pass 2: Newton's method from
  // that start (the solves of consecutive points overlap in the pipeline), and the hinted query (hint: the previous
  // foot point) wherever the monotone case cannot be proven. The result is that of the hinted query per point.
  const std::size_t n = path_.knots() - 1;
  const double h = path_.spacing();
  const auto max_walk = static_cast<std::size_t>(std::ceil(options_.search_window / h));
  std::size_t k = 0;
  bool have_k = false;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point2 q = points[i];
    if (!have_k) {  // no segment to walk from: the global search (repeated in pass 2, which keeps the result)
      const Projection p = project(q);
      out[i] = {p.s, p.d, false, false};
      if (!p.in_range) continue;
      k = std::min(n - 1, static_cast<std::size_t>((p.s - s_min()) / h));
      have_k = true;
      continue;
    }
    double g0 = knot_offset(q, k), g1 = knot_offset(q, k + 1);
    for (std::size_t steps = 0; steps < max_walk; ++steps) {
      if (g0 < 0.0 && k > 0) {
        g1 = g0, g0 = knot_offset(q, --k);
      } else if (g1 >= 0.0 && k + 1 < n) {
        g0 = g1, g1 = knot_offset(q, ++k + 1);
      } else {
        break;
      }
    }
    // Secant start inside segment k (its nearer end when the walk stopped without a sign change).
    const double f = (g0 >= 0.0 && g1 < 0.0) ? g0 / (g0 - g1) : (g0 < 0.0 ? 0.0 : 1.0);
    out[i] = {s_min() + h * (static_cast<double>(k) + f), 0.0, true, false};
  }
  // The Newton range is the first window the hinted query searches (around the previous foot point), so a root
  // accepted there is the one that query returns; only the range test waits for the previous point's result.
  // The range is predicted from the previous point's start and checked against its result afterwards, which keeps
  // consecutive solves independent.
  const double near = std::min(2.0 * h, options_.search_window);
  double previous_start = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const bool has_hint = i > 0 && out[i - 1].in_range;
    const double start = out[i].s;
    if (has_hint && out[i].in_range) {
      const auto range = segment_range(previous_start, near);
      if (project_newton(points[i], start, range.first, range.second, out[i]) &&
          range == segment_range(out[i - 1].s, near)) {
        previous_start = start;
        continue;
      }
    }
    out[i] = has_hint ? project(points[i], out[i - 1].s) : project(points[i]);
    previous_start = start;
  }
}

kernels::FrenetState CurvilinearFrame::to_frenet(const CartesianState& c) const {
  require(std::isfinite(c.x) && std::isfinite(c.y), "state position must be finite");
  return to_frenet(c, project({c.x, c.y}));
}

kernels::FrenetState CurvilinearFrame::to_frenet(const CartesianState& c, double s_hint) const {
  require(std::isfinite(c.x) && std::isfinite(c.y), "state position must be finite");
  return to_frenet(c, project({c.x, c.y}, s_hint));
}

kernels::FrenetState CurvilinearFrame::to_frenet(const CartesianState& c, const Projection& p) const {
  require(std::isfinite(c.heading) && std::isfinite(c.velocity) && std::isfinite(c.acceleration) &&
              std::isfinite(c.curvature),
          "state heading, velocity, acceleration and curvature must be finite");
  require(c.velocity >= 0.0, [&] { return std::string("state velocity must be >= 0, got " + str(c.velocity)); });
  require(p.in_range, [&] { return std::string("state (" + str(c.x) + ", " + str(c.y) + ") projects outside the frame"); });
  const ReferenceSample r = sample_reference(path_.view(), p.s, true);
  const double one_krd = 1.0 - r.kappa * p.d;
  require(one_krd > kernels::kMinOneKrD, [&] { return std::string("state lies at or beyond the reference's centre of curvature (1 - kappa d = " +
                                             str(one_krd) + ")"); });
  const double dtheta = std::remainder(c.heading - r.theta, 2.0 * std::numbers::pi);
  require(std::abs(dtheta) < 0.5 * std::numbers::pi - 1e-6, [&] { return std::string("state heads " + str(dtheta) + " rad away from the reference direction (must be within 90 degrees)"); });
  const double cos_dt = std::cos(dtheta), tan_dt = std::tan(dtheta);
  kernels::FrenetState f;
  f.s = p.s;
  f.d = p.d;
  f.d_s = one_krd * tan_dt;
  const double kd = r.dkappa * p.d + r.kappa * f.d_s;
  const double k_term = c.curvature * one_krd / cos_dt - r.kappa;
  f.d_ss = -kd * tan_dt + one_krd / (cos_dt * cos_dt) * k_term;
  f.s_dot = c.velocity * cos_dt / one_krd;
  f.d_dot = f.s_dot * f.d_s;
  f.s_ddot = (c.acceleration * cos_dt - f.s_dot * f.s_dot * (f.d_s * k_term - kd)) / one_krd;
  f.d_ddot = f.d_ss * f.s_dot * f.s_dot + f.d_s * f.s_ddot;
  return f;
}

CartesianState CurvilinearFrame::to_cartesian(const kernels::FrenetState& f) const {
  require(std::isfinite(f.s) && std::isfinite(f.d) && std::isfinite(f.d_s) && std::isfinite(f.d_ss) &&
              std::isfinite(f.s_dot) && std::isfinite(f.s_ddot),
          "Frenet state must be finite");
  const ReferenceSample r = sample_reference(path_.view(), f.s, true);
  require(r.in_range, [&] { return std::string("s = " + str(f.s) + " is outside the frame [" + str(s_min()) + ", " + str(s_max()) + "]"); });
  const auto m = kernels::scalar::frenet_to_cartesian(f.d, f.d_s, f.d_ss, r.kappa, r.dkappa, f.s_dot, f.s_ddot);
  require(m.one_krd > kernels::kMinOneKrD, "Frenet state lies at or beyond the reference's centre of curvature");
  CartesianState c;
  c.x = r.x - f.d * r.sin_theta;
  c.y = r.y + f.d * r.cos_theta;
  c.heading = r.theta + std::atan2(f.d_s, m.one_krd);
  c.velocity = m.v;
  c.acceleration = m.a;
  c.curvature = m.kappa;
  return c;
}

}  // namespace fastfrenet::planner
