#pragma once
// Shared helpers of the FastFrenet tests.

#include <cmath>
#include <vector>

#include "fastfrenet/frame/reference_path.hpp"
#include "fastfrenet/funnel/collision.hpp"
#include "fastfrenet/kernels/evaluate.hpp"
#include "fastfrenet/kernels/obstacles.hpp"
#include "fastfrenet/motion/sampling.hpp"
#include "fastfrenet/workload/reference_workload.hpp"

namespace fastfrenet::test {

/// Exact circle of radius R (counter-clockwise, starting at the origin heading +x), tabulated every h metres.
inline planner::ReferencePath circle_path(double R, double length, double h) {
  const auto n = static_cast<std::size_t>(std::round(length / h)) + 1;
  std::vector<double> x(n), y(n), th(n), k(n, 1.0 / R), dk(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double s = h * static_cast<double>(i);
    th[i] = s / R;
    x[i] = R * std::sin(s / R);
    y[i] = R * (1.0 - std::cos(s / R));
  }
  return planner::ReferencePath::from_tables(h, x, y, th, k, dk);
}

/// A clothoid-like curve with curvature kappa(s) = k0 + k1 s, heading and position integrated finely.
inline planner::ReferencePath varying_curvature_path(double k0, double k1, double length, double h) {
  const auto n = static_cast<std::size_t>(std::round(length / h)) + 1;
  std::vector<double> x(n), y(n), th(n), k(n), dk(n, k1);
  double px = 0, py = 0, pth = 0;
  const int sub = 200;
  for (std::size_t i = 0; i < n; ++i) {
    const double s = h * static_cast<double>(i);
    x[i] = px, y[i] = py, th[i] = pth, k[i] = k0 + k1 * s;
    for (int j = 0; j < sub; ++j) {  // midpoint rule on [s, s + h]
      const double ds = h / sub, sm = s + (j + 0.5) * ds;
      const double thm = k0 * sm + 0.5 * k1 * sm * sm;
      px += ds * std::cos(thm);
      py += ds * std::sin(thm);
    }
    pth = k0 * (s + h) + 0.5 * k1 * (s + h) * (s + h);
  }
  return planner::ReferencePath::from_tables(h, x, y, th, k, dk);
}

/// Every backend this machine runs.
inline std::vector<kernels::Backend> supported_backends() {
  std::vector<kernels::Backend> out;
  for (auto isa : {kernels::Isa::scalar, kernels::Isa::avx2, kernels::Isa::avx512})
    for (auto p : {kernels::Precision::float64, kernels::Precision::float32})
      if (kernels::isa_supported(isa)) out.push_back({p, isa});
  return out;
}

inline constexpr kernels::Backend kReference{kernels::Precision::float64, kernels::Isa::scalar};

/// A variant of the reference workload: sampling level, initial speed and offset, time or s-sampling, and
/// optionally another start (s0 > 0), e.g. one so late that the horizon leaves the path.
struct WorkloadVariant {
  const char* name;
  int level;
  double v0, d0;
  bool position_sampling;
  double s0 = 0.0;
};

inline soa::TrajectoryBatch make_variant_batch(const planner::ReferenceWorkload& w, const WorkloadVariant& v) {
  kernels::FrenetState x0 = w.state;
  x0.s_dot = v.v0;
  x0.d = v.d0;
  if (v.s0 > 0.0) x0.s = v.s0;
  const auto grid = v.position_sampling ? planner::position_grid(v.level, x0, w.sampling, 5.0)
                                        : planner::reference_grid(v.level, x0, w.sampling);
  soa::TrajectoryBatch b;
  planner::fill_batch(grid, x0, w.sampling, b);
  return b;
}

/// The reference workload's level-3 batch against `count` predicted obstacles with the collision screen, evaluated
/// by the scalar float backend (kernel, obstacle stage, screen): what the GPU path and its host emulation are
/// compared with. `fresh()` is an unevaluated copy of the same batch.
struct ScreenedReference {
  planner::ReferenceWorkload w = planner::reference_workload();
  WorkloadVariant variant{"level3", 3, 10.0, 0.2, false};
  std::vector<planner::PredictedObstacle> predictions;
  kernels::ObstacleSteps obstacles;
  planner::CollisionChecker checker;
  kernels::ObstacleCostSettings cs{.ego_half_length = 0.5 * w.vehicle.length, .ego_half_width = 0.5 * w.vehicle.width};
  soa::TrajectoryBatch batch;
  std::vector<kernels::ScreenVerdict> verdicts;

  explicit ScreenedReference(std::size_t count)
      : predictions(planner::reference_predictions(w, count)),
        obstacles(planner::to_obstacle_steps(predictions, w.evaluation.grid.points)),
        checker(planner::CollisionChecker::from_predictions(predictions, w.evaluation.grid.points)),
        batch(make_variant_batch(w, variant)) {
    const kernels::Backend scalar_float{kernels::Precision::float32, kernels::Isa::scalar};
    kernels::evaluate(batch, w.path.view(), w.evaluation, scalar_float);
    kernels::evaluate_obstacle_costs(batch, w.path.view(), w.evaluation, obstacles, cs, scalar_float, nullptr,
                                     &checker.screen_disks(), &verdicts);
  }
  soa::TrajectoryBatch fresh() const { return make_variant_batch(w, variant); }
};

}  // namespace fastfrenet::test
