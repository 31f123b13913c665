#include "fastfrenet/simulation/road_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "fastfrenet/kernels/errors.hpp"

namespace fastfrenet::planner {
namespace {

/// Whether the box fits the road at knot i of `path` moved by d sideways (memoised per offset index).
class KnotProbe {
 public:
  KnotProbe(const ReferencePath& path, const RoadBoundary& road, const RoadFitBox& box, double step, long reach)
      : path_(path), road_(road), box_(box), step_(step), reach_(reach),
        memo_(static_cast<std::size_t>(2 * reach + 1)) {}

  void at(std::size_t knot) {
    knot_ = knot;
    std::fill(memo_.begin(), memo_.end(), std::int8_t{-1});
  }

  bool fits(long j) {
    if (j < -reach_ || j > reach_) return false;
    std::int8_t& m = memo_[static_cast<std::size_t>(j + reach_)];
    if (m < 0) m = evaluate(static_cast<double>(j) * step_) ? 1 : 0;
    return m == 1;
  }

 private:
  bool evaluate(double d) const {
    const double theta = path_.theta()[knot_], kappa = path_.kappa()[knot_];
    const double one_minus = 1.0 - kappa * d;
    if (one_minus < 0.1) return false;  // at or beyond the centre of curvature
    const double course_kappa = kappa / one_minus;
    const double body = theta - std::asin(std::clamp(box_.rear_axle_offset * course_kappa, -1.0, 1.0));
    const double x = path_.x()[knot_] - d * std::sin(theta), y = path_.y()[knot_] + d * std::cos(theta);
    const PoseSequence pose{std::span(&x, 1), std::span(&y, 1), std::span(&body, 1), box_.half_length, box_.half_width};
    return !road_.first_violation(pose).has_value();
  }

  const ReferencePath& path_;
  const RoadBoundary& road_;
  const RoadFitBox& box_;
  double step_;
  long reach_;
  std::size_t knot_ = 0;
  std::vector<std::int8_t> memo_;
};

/// Per knot, the offset the box needs (0 where it keeps its clearance); counts the knots where nothing fits and
/// those where the box at offset 0 meets the road's edge.
std::vector<double> needed_shifts(const ReferencePath& path, const RoadBoundary& road, const RoadFitBox& box,
                                  const RoadFitOptions& o, std::size_t& unfit, std::size_t& off) {
  const long most = static_cast<long>(std::floor(o.max_shift / o.step + 1e-9));
  const long clear = static_cast<long>(std::lround(o.clearance / o.step));
  KnotProbe probe(path, road, box, o.step, most + clear);
  auto roomy = [&](long j) { return probe.fits(j) && probe.fits(j - clear) && probe.fits(j + clear); };
  std::vector<double> need(path.knots(), 0.0);
  unfit = 0, off = 0;
  for (std::size_t i = 0; i < path.knots(); ++i) {
    probe.at(i);
    off += !probe.fits(0);
    if (roomy(0)) continue;
    long found = 0;
    bool any = false;
    for (int pass = 0; pass < 2 && !any; ++pass)  // with the clearance first, then the box alone
      for (long k = pass == 0 ? 1 : 0; k <= most && !any; ++k)
        for (long j : {k, -k})
          if (!any && (pass == 0 ? roomy(j) : probe.fits(j))) any = true, found = j;
    if (any) need[i] = static_cast<double>(found) * o.step;
    else ++unfit;
  }
  return need;
}

/// The needs spread over +-smoothing (each knot takes the largest need nearby, so that a short narrow place
/// keeps its full move), then a Gaussian of that standard deviation: the moves begin and end gently.
std::vector<double> smoothed(const std::vector<double>& need, double spacing, double smoothing) {
  const std::size_t n = need.size();
  const auto half = static_cast<std::ptrdiff_t>(std::ceil(smoothing / spacing));
  std::vector<double> wide(n, 0.0), out(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, static_cast<std::ptrdiff_t>(i) - half));
    const std::size_t b = std::min(n - 1, i + static_cast<std::size_t>(half));
    for (std::size_t k = a; k <= b; ++k)
      if (std::abs(need[k]) > std::abs(wide[i])) wide[i] = need[k];
  }
  const double sigma = smoothing / spacing;
  const auto reach = 3 * half;
  for (std::size_t i = 0; i < n; ++i) {
    double sum = 0.0, weights = 0.0;
    for (std::ptrdiff_t k = -reach; k <= reach; ++k) {
      const std::ptrdiff_t j = static_cast<std::ptrdiff_t>(i) + k;
      const double w = std::exp(-0.5 * static_cast<double>(k * k) / (sigma * sigma));
      weights += w;  // beyond the ends the path is not moved: those weights count with 0
      if (j >= 0 && j < static_cast<std::ptrdiff_t>(n)) sum += w * wide[static_cast<std::size_t>(j)];
    }
    out[i] = sum / weights;
  }
  return out;
}

}  // namespace

RoadFitResult fit_reference_to_road(const ReferencePath& path, const RoadBoundary& road, const RoadFitBox& box,
                                    const SplineFitOptions& fit, const RoadFitOptions& o) {
  if (!(o.clearance >= 0.0) || !(o.max_shift > 0.0) || !(o.step > 0.0) || !(o.step <= o.max_shift) ||
      !(o.smoothing > 0.0) || o.iterations < 0 || !(box.half_length > 0.0) || !(box.half_width > 0.0) ||
      !(box.rear_axle_offset >= 0.0) || !std::isfinite(o.clearance + o.max_shift + o.smoothing + box.rear_axle_offset))
    throw InvalidInput("road fit: clearance >= 0, 0 < step <= max_shift, smoothing > 0, iterations >= 0 and a box "
                       "with positive half sizes are required");
  // The moved points come from a smooth curve: fitted closely, the spline keeps the moves.
  SplineFitOptions refit = fit;
  refit.tolerance = std::min(fit.tolerance, 0.5 * o.step + 0.02);
  RoadFitResult best{path};  // the round with the fewest knots off the road (a later one on ties: more clearance)
  ReferencePath current = path;
  double moved_so_far = 0.0;
  for (std::size_t round = 0;; ++round) {
    std::size_t unfit = 0, off = 0;
    const std::vector<double> need = needed_shifts(current, road, box, o, unfit, off);
    if (round == 0) {
      best.off_road_before = best.off_road_after = off, best.unfit_knots = unfit;
      best.moved_knots = static_cast<std::size_t>(std::count_if(need.begin(), need.end(), [](double v) { return v != 0.0; }));
    } else if (off <= best.off_road_after) {  // smoothing can push a knot next to a move over an edge: kept only if not worse
      best.path = current, best.off_road_after = off, best.unfit_knots = unfit;
      best.rounds = round, best.largest_shift = moved_so_far;
    }
    const bool any = std::any_of(need.begin(), need.end(), [](double v) { return v != 0.0; });
    if (!any || round == static_cast<std::size_t>(o.iterations)) break;
    const std::vector<double> shift = smoothed(need, current.spacing(), o.smoothing);
    std::vector<Point2> points(current.knots());
    double largest = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double th = current.theta()[i];
      points[i] = {current.x()[i] - shift[i] * std::sin(th), current.y()[i] + shift[i] * std::cos(th)};
      largest = std::max(largest, std::abs(shift[i]));
    }
    try {
      current = fit_reference_path(points, refit).path;
    } catch (const InvalidInput&) {
      break;  // cannot happen for points off a smooth curve; if it does, the best path so far stands
    }
    moved_so_far += largest;
  }
  return best;
}

}  // namespace fastfrenet::planner
