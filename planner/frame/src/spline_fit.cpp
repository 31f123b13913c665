#include "fastfrenet/frame/spline_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "fastfrenet/kernels/errors.hpp"

namespace fastfrenet::planner {
namespace {

constexpr int kDegree = 5;
constexpr int kBand = kDegree;  // half-bandwidth of the normal equations

void require(bool ok, const std::string& message) {
  if (!ok) throw InvalidInput("spline fit: " + message);
}

/// Values and first three derivatives (per knot unit) of the 6 uniform quintic B-splines that are nonzero at local
/// coordinate x in [0, 1) of a knot interval (Cox-de Boor on integer knots; index j belongs to coefficient m + j).
struct Basis {
  std::array<double, 6> v, d1, d2, d3;
};

Basis quintic_basis(double x) {
  // b[k][j]: degree-k B-splines on the interval, j = 0..k.
  double b[kDegree + 1][kDegree + 1] = {};
  b[0][0] = 1.0;
  for (int k = 1; k <= kDegree; ++k)
    for (int j = 0; j <= k; ++j) {
      const double left = j > 0 ? b[k - 1][j - 1] : 0.0;
      const double right = j < k ? b[k - 1][j] : 0.0;
      b[k][j] = ((x + k - j) * left + (j + 1 - x) * right) / k;
    }
  auto at = [&](int k, int j) { return j >= 0 && j <= k ? b[k][j] : 0.0; };
  Basis r;
  for (int j = 0; j <= kDegree; ++j) {
    r.v[j] = b[5][j];
    r.d1[j] = at(4, j - 1) - at(4, j);
    r.d2[j] = at(3, j - 2) - 2 * at(3, j - 1) + at(3, j);
    r.d3[j] = at(2, j - 3) - 3 * at(2, j - 2) + 3 * at(2, j - 1) - at(2, j);
  }
  return r;
}

/// The uniform quintic B-splines of one knot interval in the power basis: B_j(x) = sum_k kPowerBasis[k][j] x^k / 120
/// (the same functions quintic_basis evaluates by Cox-de Boor; used where a curve is evaluated many times).
constexpr double kPowerBasis[6][6] = {{1, 26, 66, 26, 1, 0},      {-5, -50, 0, 50, 5, 0}, {10, 20, -60, 20, 10, 0},
                                      {-10, 20, 0, -20, 10, 0}, {5, -20, 30, -20, 5, 0}, {-1, 5, -10, 10, -5, 1}};

/// A uniform quintic B-spline curve over the parameter range [t0, t0 + K * delta].
struct Spline {
  double t0 = 0.0, delta = 1.0;
  int intervals = 1;
  std::vector<double> cx, cy;  // intervals + 5 coefficients
  /// Per interval, x(u) and y(u) as quintics in the local coordinate (power basis; filled by to_power_basis()).
  std::vector<std::array<double, 6>> px, py;

  struct Eval {
    double x, y, dx, dy, ddx, ddy, dddx, dddy;  // derivatives per knot unit
  };
  void locate(double t, int& m, double& x) const {
    const double u = (t - t0) / delta;
    m = std::clamp(static_cast<int>(std::floor(u)), 0, intervals - 1);
    x = u - m;
  }
  void to_power_basis() {
    px.assign(intervals, {}), py.assign(intervals, {});
    for (int m = 0; m < intervals; ++m)
      for (int k = 0; k <= kDegree; ++k)
        for (int j = 0; j <= kDegree; ++j) {
          px[m][k] += kPowerBasis[k][j] / 120.0 * cx[m + j];
          py[m][k] += kPowerBasis[k][j] / 120.0 * cy[m + j];
        }
  }
  static void horner(const std::array<double, 6>& a, double x, double& v, double& d1, double& d2, double& d3) {
    v = a[0] + x * (a[1] + x * (a[2] + x * (a[3] + x * (a[4] + x * a[5]))));
    d1 = a[1] + x * (2 * a[2] + x * (3 * a[3] + x * (4 * a[4] + x * 5 * a[5])));
    d2 = 2 * a[2] + x * (6 * a[3] + x * (12 * a[4] + x * 20 * a[5]));
    d3 = 6 * a[3] + x * (24 * a[4] + x * 60 * a[5]);
  }
  Eval eval_local(int m, double x) const {
    Eval e{};
    horner(px[m], x, e.x, e.dx, e.ddx, e.dddx);
    horner(py[m], x, e.y, e.dy, e.ddy, e.dddy);
    return e;
  }
  double speed(int m, double x) const {  // |dp/du|, metres per knot unit
    const auto& a = px[m];
    const auto& b = py[m];
    const double dx = a[1] + x * (2 * a[2] + x * (3 * a[3] + x * (4 * a[4] + x * 5 * a[5])));
    const double dy = b[1] + x * (2 * b[2] + x * (3 * b[3] + x * (4 * b[4] + x * 5 * b[5])));
    return std::sqrt(dx * dx + dy * dy);
  }
  /// Arc length over local [0, x] of interval m (5-point Gauss-Legendre).
  double arc(int m, double x) const {
    static constexpr double node[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                                       0.9061798459386640};
    static constexpr double weight[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                         0.4786286704993665, 0.2369268850561891};
    double sum = 0.0;
    for (int k = 0; k < 5; ++k) sum += weight[k] * speed(m, 0.5 * x * (node[k] + 1.0));
    return 0.5 * x * sum;
  }
};

/// Banded symmetric positive definite system (half-bandwidth kBand), solved by Cholesky.
struct BandedSystem {
  int n;
  std::vector<double> a;  // a[i * (kBand + 1) + k] = A(i, i + k)
  explicit BandedSystem(int size) : n(size), a(static_cast<std::size_t>(size) * (kBand + 1), 0.0) {}
  double& at(int i, int j) { return a[static_cast<std::size_t>(std::min(i, j)) * (kBand + 1) + std::abs(i - j)]; }
  /// Solves in place for two right-hand sides; false if the matrix is not positive definite.
  bool solve(std::vector<double>& bx, std::vector<double>& by) const {
    // Band Cholesky A = L L^T; l[i * W + k] = L(i, i - k), W = kBand + 1.
    constexpr int W = kBand + 1;
    std::vector<double> l(a.size(), 0.0);
    for (int i = 0; i < n; ++i) {
      double* li = l.data() + static_cast<std::size_t>(i) * W;
      const int j0 = std::max(0, i - kBand);
      for (int j = j0; j <= i; ++j) {
        const double* lj = l.data() + static_cast<std::size_t>(j) * W;
        double sum = a[static_cast<std::size_t>(j) * W + (i - j)];
        for (int k = j0; k < j; ++k) sum -= li[i - k] * lj[j - k];
        if (i == j) {
          if (!(sum > 0.0)) return false;
          li[0] = std::sqrt(sum);
        } else {
          li[i - j] = sum / lj[0];
        }
      }
    }
    for (auto* b : {&bx, &by}) {
      double* v = b->data();
      for (int i = 0; i < n; ++i) {
        const double* li = l.data() + static_cast<std::size_t>(i) * W;
        double sum = v[i];
        for (int k = std::max(0, i - kBand); k < i; ++k) sum -= li[i - k] * v[k];
        v[i] = sum / li[0];
      }
      for (int i = n - 1; i >= 0; --i) {
        double sum = v[i];
        for (int k = i + 1; k <= std::min(n - 1, i + kBand); ++k) sum -= l[static_cast<std::size_t>(k) * W + (k - i)] * v[k];
        v[i] = sum / l[static_cast<std::size_t>(i) * W];
      }
    }
    return true;
  }
};

struct Data {
  std::vector<double> t, x, y;
  std::vector<double> w;  ///< least-squares weight per point (empty: all 1)
  double weight(std::size_t i) const { return w.empty() ? 1.0 : w[i]; }
};

/// Weight of the continuation points beyond the ends (data points weigh 1).
constexpr double kContinuationWeight = 0.25;

/// The least-squares part of the normal equations for one knot layout, built once and reused for every penalty
/// the bisection tries (only the penalty term and the factorisation change).
struct Problem {
  const Data* data;
  std::size_t first_checked = 0, last_checked = 0;  // the points held to the tolerance
  std::vector<int> interval;                 // per point
  std::vector<std::array<double, 6>> basis;  // per point
  BandedSystem btb{1};
  std::vector<double> btx, bty;

  Problem(const Data& d, const Spline& s) : data(&d), btb(s.intervals + kDegree) {
    const int m_coef = s.intervals + kDegree;
    btx.assign(m_coef, 0.0);
    bty.assign(m_coef, 0.0);
    for (std::size_t i = 0; i < d.t.size(); ++i) {
      int m;
      double x;
      s.locate(d.t[i], m, x);
      const Basis b = quintic_basis(x);
      interval.push_back(m);
      basis.push_back(b.v);
      const double wi = d.weight(i);
      for (int j = 0; j <= kDegree; ++j) {
        btx[m + j] += wi * b.v[j] * d.x[i];
        bty[m + j] += wi * b.v[j] * d.y[i];
        for (int k = j; k <= kDegree; ++k) btb.at(m + j, m + k) += wi * b.v[j] * b.v[k];
      }
    }
  }

  /// Solves for `penalty` into s's coefficients; returns the largest distance from a point (inf on failure).
  double solve(double penalty, Spline& s) const {
    BandedSystem sys = btb;
    const int m_coef = sys.n;
    static constexpr double w[4] = {1.0, -3.0, 3.0, -1.0};
    for (int r = 0; r + 3 < m_coef; ++r)
      for (int j = 0; j < 4; ++j)
        for (int k = j; k < 4; ++k) sys.at(r + j, r + k) += penalty * w[j] * w[k];
    // A tiny ridge keeps coefficients without data determined (penalty ~0 and knots denser than the points).
    for (int i = 0; i < m_coef; ++i) sys.at(i, i) += 1e-12;
    std::vector<double> cx = btx, cy = bty;
    if (!sys.solve(cx, cy)) return std::numeric_limits<double>::infinity();
    double worst = 0.0;
    for (std::size_t i = first_checked; i < last_checked; ++i) {
      double x = 0.0, y = 0.0;
      for (int j = 0; j <= kDegree; ++j) x += basis[i][j] * cx[interval[i] + j], y += basis[i][j] * cy[interval[i] + j];
      const double ex = x - data->x[i], ey = y - data->y[i];
      worst = std::max(worst, ex * ex + ey * ey);
    }
    s.cx = std::move(cx);
    s.cy = std::move(cy);
    return std::sqrt(worst);
  }
};

/// Points continuing the curve beyond its start (end = false) or its end (end = true), `count` of them `step`
/// apart, on the clothoid theta(r) = theta0 + kappa0 r + dkappa r^2 / 2 fitted by least squares to the chord
/// directions of the last few metres (a chord's direction is the heading at its midpoint: exact for lines and
/// circles, second order for clothoids; the least squares average noise out). Fitting these points too, with a low
/// weight and not held to the tolerance, removes most of the end effect of the penalised fit: without them the
/// curvature at the ends of the reference road was off by a fifth of its amplitude, and a circle's by 3e-5.
struct Continuation {
  std::vector<Point2> points;
  double weight;  ///< least-squares weight: kContinuationWeight, less where the end is noisy
};

Continuation continuation(const Data& d, bool end, int count, double step) {
  const std::size_t n = d.t.size();
  auto at = [&](std::size_t k) { return end ? Point2{d.x[n - 1 - k], d.y[n - 1 - k]} : Point2{d.x[k], d.y[k]}; };
  auto t_from_end = [&](std::size_t k) { return end ? d.t[n - 1] - d.t[n - 1 - k] : d.t[k] - d.t[0]; };
  const double window = std::min(8.0, 0.5 * t_from_end(n - 1));
  std::size_t last = 1;
  while (last + 1 < n && t_from_end(last + 1) <= window) ++last;
  // Least squares for theta(r) over the chords (k, k + 1), r = chord midpoint distance from the end, inwards.
  const int terms = last >= 3 ? 3 : (last >= 2 ? 2 : 1);
  double M[3][4] = {};
  double prev = 0.0;
  for (std::size_t k = 0; k < last; ++k) {
    const Point2 p = at(k), q = at(k + 1);
    double th = std::atan2(q.y - p.y, q.x - p.x);
    if (k > 0) th = prev + std::remainder(th - prev, 2.0 * std::numbers::pi);  // unwrap
    prev = th;
    const double r = 0.5 * (t_from_end(k) + t_from_end(k + 1));
    const double pw[3] = {1.0, r, 0.5 * r * r};
    for (int i = 0; i < terms; ++i) {
      for (int j = 0; j < terms; ++j) M[i][j] += pw[i] * pw[j];
      M[i][3] += pw[i] * th;
    }
  }
  double c[3] = {prev, 0.0, 0.0};
  bool solved = true;
  for (int col = 0; col < terms && solved; ++col) {
    int piv = col;
    for (int r = col + 1; r < terms; ++r)
      if (std::abs(M[r][col]) > std::abs(M[piv][col])) piv = r;
    if (std::abs(M[piv][col]) < 1e-14) solved = false;
    std::swap(M[col], M[piv]);
    for (int r = 0; r < terms && solved; ++r) {
      if (r == col) continue;
      const double f = M[r][col] / M[col][col];
      for (int k = col; k < 4; ++k) M[r][k] -= f * M[col][k];
    }
  }
  if (solved)
    for (int i = 0; i < terms; ++i) c[i] = M[i][3] / M[i][i];
  // Noisy ends (chord directions scattered about the fitted clothoid) get less say: weight ~ 1 / variance.
  double sq = 0.0;
  prev = 0.0;
  for (std::size_t k = 0; k < last; ++k) {
    const Point2 p = at(k), q = at(k + 1);
    double th = std::atan2(q.y - p.y, q.x - p.x);
    if (k > 0) th = prev + std::remainder(th - prev, 2.0 * std::numbers::pi);
    prev = th;
    const double r = 0.5 * (t_from_end(k) + t_from_end(k + 1));
    const double e = th - (c[0] + c[1] * r + 0.5 * c[2] * r * r);
    sq += e * e;
  }
  const double rms = std::sqrt(sq / static_cast<double>(last));
  const double weight = kContinuationWeight / (1.0 + (rms / 1e-3) * (rms / 1e-3));
  // Outwards (sigma = distance beyond the end, r = -sigma) the orientation is reversed.
  auto heading_out = [&](double sigma) {
    const double r = -sigma;
    return c[0] + c[1] * r + 0.5 * c[2] * r * r + std::numbers::pi;
  };
  std::vector<Point2> out;
  Point2 p = at(0);
  constexpr int kSub = 16;
  for (int k = 1; k <= count; ++k) {
    for (int j = 0; j < kSub; ++j) {  // midpoint rule
      const double h = step / kSub, mid = step * (k - 1) + h * (j + 0.5);
      p.x += h * std::cos(heading_out(mid));
      p.y += h * std::sin(heading_out(mid));
    }
    out.push_back(p);
  }
  return {std::move(out), weight};
}

}  // namespace

SplineFit fit_reference_path(std::span<const Point2> points, const SplineFitOptions& o) {
  require(std::isfinite(o.spacing) && o.spacing > 0.0, "spacing must be > 0");
  require(std::isfinite(o.tolerance) && o.tolerance > 0.0, "tolerance must be > 0");
  require(std::isfinite(o.knot_spacing) && o.knot_spacing > 0.0, "knot_spacing must be > 0");
  // Distinct points and their chord-length parameter.
  std::vector<Point2> pts;
  for (std::size_t i = 0; i < points.size(); ++i) {
    require(std::isfinite(points[i].x) && std::isfinite(points[i].y),
            "point " + std::to_string(i) + " is not finite");
    if (!pts.empty() && std::hypot(points[i].x - pts.back().x, points[i].y - pts.back().y) <= 1e-9) continue;
    pts.push_back(points[i]);
  }
  if (o.closed && pts.size() > 1 && std::hypot(pts.front().x - pts.back().x, pts.front().y - pts.back().y) <= 1e-9)
    pts.pop_back();  // the loop's closing point is implied
  require(pts.size() >= (o.closed ? 3u : 2u), "needs at least " + std::string(o.closed ? "3" : "2") +
                                                  " distinct points, got " + std::to_string(pts.size()));
  // Fit in coordinates relative to the first point: the least-squares system of UTM-sized values (1e6..1e7 m)
  // otherwise loses millimetres to centimetres to cancellation. The result is moved back at the end.
  const Point2 origin = pts.front();
  for (Point2& p : pts) p.x -= origin.x, p.y -= origin.y;
  // The tolerance holds for the polyline, not only its vertices: segments longer than a knot spacing get evenly
  // spaced interior points (a map's straight lanelet of 3 points over 70 m otherwise leaves the fit free to bulge
  // between them).
  {
    double total = 0.0;
    for (std::size_t i = 1; i < pts.size(); ++i) total += std::hypot(pts[i].x - pts[i - 1].x, pts[i].y - pts[i - 1].y);
    // Every count below follows from the length over a spacing: bounded here, before anything is allocated.
    require(total / o.knot_spacing < static_cast<double>(kMaxPathKnots) && total / o.spacing < static_cast<double>(kMaxPathKnots) &&
                pts.size() < kMaxPathKnots,
            "a centre line of " + std::to_string(total) + " m (" + std::to_string(pts.size()) + " points) at knot_spacing " +
                std::to_string(o.knot_spacing) + " m and spacing " + std::to_string(o.spacing) +
                " m needs more than 1,000,000 knots (kMaxPathKnots)");
    std::vector<Point2> dense{pts.front()};
    for (std::size_t i = 1; i < pts.size(); ++i) {
      const double len = std::hypot(pts[i].x - pts[i - 1].x, pts[i].y - pts[i - 1].y);
      const auto pieces = static_cast<std::size_t>(std::min(std::ceil(len / o.knot_spacing), 1e5));
      for (std::size_t k = 1; k < pieces; ++k) {
        const double f = static_cast<double>(k) / static_cast<double>(pieces);
        dense.push_back({pts[i - 1].x + f * (pts[i].x - pts[i - 1].x), pts[i - 1].y + f * (pts[i].y - pts[i - 1].y)});
      }
      dense.push_back(pts[i]);
    }
    pts = std::move(dense);
  }
  Data data;
  double t = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (i > 0) t += std::hypot(pts[i].x - pts[i - 1].x, pts[i].y - pts[i - 1].y);
    data.t.push_back(t), data.x.push_back(pts[i].x), data.y.push_back(pts[i].y);
  }
  double lap = t;
  if (o.closed) {
    // One lap plus a margin of points from the other end on both sides, so that the open fit is periodic to
    // rounding over the lap (the spline's support is 6 knots).
    lap = t + std::hypot(pts.front().x - pts.back().x, pts.front().y - pts.back().y);
    const double margin = std::min(0.5 * lap, std::max(20.0, 12.0 * o.knot_spacing));
    Data wrapped;
    const std::size_t n = pts.size();
    for (std::size_t i = 0; i < n; ++i)  // before: the end of the lap
      if (data.t[i] - lap >= -margin) wrapped.t.push_back(data.t[i] - lap), wrapped.x.push_back(data.x[i]),
                                          wrapped.y.push_back(data.y[i]);
    for (std::size_t i = 0; i < n; ++i)
      wrapped.t.push_back(data.t[i]), wrapped.x.push_back(data.x[i]), wrapped.y.push_back(data.y[i]);
    for (std::size_t i = 0; i < n && data.t[i] + lap <= lap + margin; ++i)
      wrapped.t.push_back(data.t[i] + lap), wrapped.x.push_back(data.x[i]), wrapped.y.push_back(data.y[i]);
    data = std::move(wrapped);
  }
  const double mean_spacing = (data.t.back() - data.t.front()) / static_cast<double>(data.t.size() - 1);
  // Open curves: continue both ends on their osculating circles for three knot spacings (see continuation()).
  // Only the original points [first_checked, last_checked) count against the tolerance.
  std::size_t first_checked = 0, last_checked = data.t.size();
  if (!o.closed && pts.size() >= 3) {
    // Bounded: points closer than the double resolution of far-off coordinates would make mean_spacing ~0.
    const int count = static_cast<int>(std::clamp(std::ceil(8.0 * o.knot_spacing / mean_spacing), 3.0, 10000.0));
    const Continuation cb = continuation(data, false, count, mean_spacing);
    const Continuation ca = continuation(data, true, count, mean_spacing);
    const auto& before = cb.points;
    const auto& after = ca.points;
    // Chord-length parameters for the continuations too, so the parameterisation stays consistent.
    std::vector<double> t_before(count);
    Point2 prev{data.x.front(), data.y.front()};
    double tb = data.t.front();
    for (int k = 0; k < count; ++k) {
      tb -= std::hypot(before[k].x - prev.x, before[k].y - prev.y);
      t_before[k] = tb;
      prev = before[k];
    }
    Data ext;
    for (int k = count - 1; k >= 0; --k)
      ext.t.push_back(t_before[k]), ext.x.push_back(before[k].x), ext.y.push_back(before[k].y);
    first_checked = ext.t.size();
    for (std::size_t i = 0; i < data.t.size(); ++i)
      ext.t.push_back(data.t[i]), ext.x.push_back(data.x[i]), ext.y.push_back(data.y[i]);
    last_checked = ext.t.size();
    prev = {data.x.back(), data.y.back()};
    double ta = data.t.back();
    for (int k = 0; k < count; ++k) {
      ta += std::hypot(after[k].x - prev.x, after[k].y - prev.y);
      ext.t.push_back(ta), ext.x.push_back(after[k].x), ext.y.push_back(after[k].y);
      prev = after[k];
    }
    ext.w.assign(ext.t.size(), 1.0);
    std::fill(ext.w.begin(), ext.w.begin() + static_cast<std::ptrdiff_t>(first_checked), cb.weight);
    std::fill(ext.w.begin() + static_cast<std::ptrdiff_t>(last_checked), ext.w.end(), ca.weight);
    data = std::move(ext);
  }
  const double t_lo = data.t.front(), t_hi = data.t.back();

  // Knots: refine until the least-squares fit is within tolerance (or the knots are as dense as the points).
  Spline spline;
  double knot = o.knot_spacing;
  auto layout = [&](double k) {
    spline.t0 = t_lo;
    spline.intervals = std::max(1, static_cast<int>(std::ceil((t_hi - t_lo) / k - 1e-9)));
    spline.delta = (t_hi - t_lo) / spline.intervals;
  };
  constexpr double kLogMin = -14.0, kLogMax = 6.0;
  layout(knot);
  auto make_problem = [&] {
    auto p = std::make_unique<Problem>(data, spline);
    p->first_checked = first_checked;
    p->last_checked = last_checked;
    return p;
  };
  auto problem = make_problem();
  double dev = problem->solve(std::pow(10.0, kLogMin), spline);
  // At least two points per knot interval: denser knots leave the spline free to wiggle between the points.
  const double min_knot = 2.0 * mean_spacing;
  while (dev > o.tolerance && knot > min_knot) {
    knot = std::max(0.5 * knot, min_knot);
    layout(knot);
    problem = make_problem();
    dev = problem->solve(std::pow(10.0, kLogMin), spline);
  }
  SplineFit result;
  result.penalty = std::pow(10.0, kLogMin);
  if (dev <= o.tolerance) {
    // Smoothest fit within tolerance: bisection on log10(penalty) (the deviation grows with the penalty); 8 steps
    // resolve the penalty to a factor of 1.2.
    Spline trial = spline;
    const double dev_max = problem->solve(std::pow(10.0, kLogMax), trial);
    if (dev_max <= o.tolerance) {
      spline = trial, dev = dev_max, result.penalty = std::pow(10.0, kLogMax);
    } else {
      double lo = kLogMin, hi = kLogMax;
      for (int it = 0; it < 8; ++it) {
        const double mid = 0.5 * (lo + hi);
        const double d = problem->solve(std::pow(10.0, mid), trial);
        if (d <= o.tolerance) {
          lo = mid, spline = trial, dev = d, result.penalty = std::pow(10.0, mid);
        } else {
          hi = mid;
        }
      }
    }
  }
  result.max_deviation = dev;
  result.within_tolerance = dev <= o.tolerance;

  // Arc length: per interval, then from the origin (t = 0, the first input point).
  spline.to_power_basis();
  std::vector<double> cum(spline.intervals + 1, 0.0);
  for (int m = 0; m < spline.intervals; ++m) cum[m + 1] = cum[m] + spline.arc(m, 1.0);
  auto arc_at = [&](double t) {  // arc length from the start of the spline to parameter t
    int mi;
    double xi;
    spline.locate(t, mi, xi);
    return cum[mi] + spline.arc(mi, xi);
  };
  const double s_origin = arc_at(0.0);  // the first input point is s = 0
  const double length = arc_at(lap) - s_origin;  // lap: the last point (open) or the closing point (loop)
  int m0;
  double x0;
  spline.locate(0.0, m0, x0);
  require(length > 0.0, "the fitted curve has zero length");
  require(length / o.spacing < static_cast<double>(kMaxPathKnots),
          "the fitted curve of " + std::to_string(length) + " m at spacing " + std::to_string(o.spacing) +
              " m needs more than 1,000,000 knots (kMaxPathKnots)");
  const auto knots = static_cast<std::size_t>(std::ceil(length / o.spacing - 1e-9)) + 1;
  const double h = length / static_cast<double>(knots - 1);
  std::vector<double> X(knots), Y(knots), TH(knots), K(knots), DK(knots);
  int m = m0;
  for (std::size_t k = 0; k < knots; ++k) {
    const double target = s_origin + h * static_cast<double>(k);
    while (m + 1 < spline.intervals && cum[m + 1] <= target) ++m;
    double x = std::clamp((target - cum[m]) / std::max(cum[m + 1] - cum[m], 1e-12), 0.0, 1.0);
    for (int it = 0; it < 8; ++it) {  // Newton on the arc length within the interval
      const double f = cum[m] + spline.arc(m, x) - target;
      if (std::abs(f) < 1e-12 * (1.0 + std::abs(target))) break;
      x = std::clamp(x - f / std::max(spline.speed(m, x), 1e-12), 0.0, 1.0);
    }
    const auto e = spline.eval_local(m, x);
    const double sp2 = e.dx * e.dx + e.dy * e.dy, sp = std::sqrt(sp2);
    const double cross = e.dx * e.ddy - e.dy * e.ddx;
    const double dcross = e.dx * e.dddy - e.dy * e.dddx;  // d/du of the cross product
    const double dot = e.dx * e.ddx + e.dy * e.ddy;
    X[k] = e.x + origin.x, Y[k] = e.y + origin.y;
    TH[k] = std::atan2(e.dy, e.dx);
    if (k > 0) {  // unwrap
      while (TH[k] - TH[k - 1] > std::numbers::pi) TH[k] -= 2 * std::numbers::pi;
      while (TH[k] - TH[k - 1] < -std::numbers::pi) TH[k] += 2 * std::numbers::pi;
    }
    K[k] = cross / (sp2 * sp);
    DK[k] = (dcross * sp2 - 3.0 * cross * dot) / (sp2 * sp2 * sp) / sp;  // dkappa/du / |dp/du|
  }
  result.path = ReferencePath::from_tables(h, std::move(X), std::move(Y), std::move(TH), std::move(K), std::move(DK));
  return result;
}

}  // namespace fastfrenet::planner
