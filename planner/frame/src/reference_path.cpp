#include "fastfrenet/frame/reference_path.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/polynomial.hpp"

namespace fastfrenet::planner {
namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw InvalidInput("reference path: " + message);
}

/// Central differences of a uniformly sampled table (one-sided second-order at the ends).
std::vector<double> derivative(const std::vector<double>& f, double h) {
  const std::size_t n = f.size();
  std::vector<double> df(n);
  if (n == 2) {
    df[0] = df[1] = (f[1] - f[0]) / h;
    return df;
  }
  for (std::size_t i = 1; i + 1 < n; ++i) df[i] = (f[i + 1] - f[i - 1]) / (2 * h);
  df[0] = (-3 * f[0] + 4 * f[1] - f[2]) / (2 * h);
  df[n - 1] = (3 * f[n - 1] - 4 * f[n - 2] + f[n - 3]) / (2 * h);
  return df;
}

}  // namespace

ReferencePath ReferencePath::from_tables(double spacing, std::vector<double> x, std::vector<double> y,
                                         std::vector<double> theta, std::vector<double> kappa,
                                         std::vector<double> dkappa) {
  require(std::isfinite(spacing) && spacing > 0.0, "spacing must be finite and > 0, got " + std::to_string(spacing));
  const std::size_t n = x.size();
  require(n >= 2, "needs at least 2 knots, got " + std::to_string(n));
  require(y.size() == n && theta.size() == n && kappa.size() == n && dkappa.size() == n,
          "tables x, y, theta, kappa, dkappa must have equal sizes");
  for (std::size_t i = 0; i < n; ++i) {
    require(std::isfinite(x[i]) && std::isfinite(y[i]) && std::isfinite(theta[i]) && std::isfinite(kappa[i]) &&
                std::isfinite(dkappa[i]),
            "knot " + std::to_string(i) + " has a value that is not finite");
  }
  ReferencePath p;
  p.spacing_ = spacing;
  p.x_ = std::move(x), p.y_ = std::move(y), p.theta_ = std::move(theta), p.kappa_ = std::move(kappa);
  p.dkappa_ = std::move(dkappa);
  p.build_segments();
  return p;
}

ReferencePath ReferencePath::from_polyline(std::span<const Point2> points, double spacing) {
  require(std::isfinite(spacing) && spacing > 0.0, "spacing must be finite and > 0, got " + std::to_string(spacing));
  std::vector<Point2> pts;
  std::vector<double> arc;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point2 q = points[i];
    require(std::isfinite(q.x) && std::isfinite(q.y), "polyline point " + std::to_string(i) + " is not finite");
    if (!pts.empty()) {
      const double ds = std::hypot(q.x - pts.back().x, q.y - pts.back().y);
      if (ds <= 1e-12) continue;  // duplicate point
      arc.push_back(arc.back() + ds);
    } else {
      arc.push_back(0.0);
    }
    pts.push_back(q);
  }
  require(pts.size() >= 2, "needs at least 2 distinct points, got " + std::to_string(pts.size()));
  const double length = arc.back();
  require(length / spacing < static_cast<double>(kMaxPathKnots),
          "a polyline of " + std::to_string(length) + " m at spacing " + std::to_string(spacing) +
              " m needs more than 1,000,000 knots (kMaxPathKnots)");
  const std::size_t segments = static_cast<std::size_t>(std::ceil(length / spacing - 1e-9));
  const std::size_t n = std::max<std::size_t>(segments, 1) + 1;
  const double h = length / static_cast<double>(n - 1);
  std::vector<double> x(n), y(n);
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double s = std::min(length, h * static_cast<double>(i));
    while (j + 2 < arc.size() && arc[j + 1] < s) ++j;
    const double f = (s - arc[j]) / (arc[j + 1] - arc[j]);
    x[i] = pts[j].x + f * (pts[j + 1].x - pts[j].x);
    y[i] = pts[j].y + f * (pts[j + 1].y - pts[j].y);
  }
  // Heading: direction of the central difference; second-order one-sided differences at the ends.
  const std::vector<double> dx = derivative(x, h), dy = derivative(y, h);
  std::vector<double> theta(n);
  for (std::size_t i = 0; i < n; ++i) {
    theta[i] = std::atan2(dy[i], dx[i]);
    if (i > 0) {  // unwrap
      while (theta[i] - theta[i - 1] > std::numbers::pi) theta[i] -= 2 * std::numbers::pi;
      while (theta[i] - theta[i - 1] < -std::numbers::pi) theta[i] += 2 * std::numbers::pi;
    }
  }
  std::vector<double> kappa = derivative(theta, h);
  std::vector<double> dkappa = derivative(kappa, h);
  return from_tables(h, std::move(x), std::move(y), std::move(theta), std::move(kappa), std::move(dkappa));
}

ReferencePath ReferencePath::extended(double before, double after) const {
  require(std::isfinite(before) && std::isfinite(after) && before >= 0.0 && after >= 0.0,
          "extension lengths must be finite and >= 0");
  const auto nb = static_cast<std::size_t>(std::ceil(before / spacing_ - 1e-9));
  const auto na = static_cast<std::size_t>(std::ceil(after / spacing_ - 1e-9));
  const std::size_t n = x_.size();
  std::vector<double> x, y, th, k, dk;
  x.reserve(n + nb + na);
  auto push = [&](double px, double py, double pt, double pk, double pdk) {
    x.push_back(px), y.push_back(py), th.push_back(pt), k.push_back(pk), dk.push_back(pdk);
  };
  const double c0 = std::cos(theta_.front()), s0 = std::sin(theta_.front());
  for (std::size_t i = nb; i > 0; --i) {
    const double back = spacing_ * static_cast<double>(i);
    push(x_.front() - back * c0, y_.front() - back * s0, theta_.front(), 0.0, 0.0);
  }
  for (std::size_t i = 0; i < n; ++i) push(x_[i], y_[i], theta_[i], kappa_[i], dkappa_[i]);
  const double c1 = std::cos(theta_.back()), s1 = std::sin(theta_.back());
  for (std::size_t i = 1; i <= na; ++i) {
    const double ahead = spacing_ * static_cast<double>(i);
    push(x_.back() + ahead * c1, y_.back() + ahead * s1, theta_.back(), 0.0, 0.0);
  }
  ReferencePath p = from_tables(spacing_, std::move(x), std::move(y), std::move(th), std::move(k), std::move(dk));
  p.s_begin_ = s_begin_ - spacing_ * static_cast<double>(nb);
  return p;
}

void ReferencePath::build_segments() {
  using kernels::scalar::quintic_coefficients;
  const double h = spacing_;
  segments_.resize(x_.size() - 1);
  double c1 = std::cos(theta_[0]), s1 = std::sin(theta_[0]);
  for (std::size_t i = 0; i + 1 < x_.size(); ++i) {
    kernels::PathSegment& seg = segments_[i];
    const auto th = quintic_coefficients(theta_[i], kappa_[i], dkappa_[i], theta_[i + 1], kappa_[i + 1],
                                         dkappa_[i + 1], h);
    for (int k = 0; k < 6; ++k) seg.theta[k] = th[k];
    kernels::set_derivative_coefficients(seg);
    const double c0 = c1, s0 = s1;  // each knot's cos and sin once
    c1 = std::cos(theta_[i + 1]), s1 = std::sin(theta_[i + 1]);
    auto hermite = [h](double p0, double p1, double m0, double m1, double* c) {
      c[0] = p0;
      c[1] = m0;
      c[2] = (3 * (p1 - p0) / h - 2 * m0 - m1) / h;
      c[3] = (m0 + m1 - 2 * (p1 - p0) / h) / (h * h);
    };
    hermite(x_[i], x_[i + 1], c0, c1, seg.x);
    hermite(y_[i], y_[i + 1], s0, s1, seg.y);
    seg.cos0 = c0;
    seg.sin0 = s0;
  }
}

kernels::ReferencePathView ReferencePath::view() const noexcept {
  return {std::span<const kernels::PathSegment>(segments_), spacing_, 1.0 / spacing_, length(), s_begin_};
}

}  // namespace fastfrenet::planner
