#pragma once
/// \file
/// The reference workload of the paper's timing table (docs/benchmarks.md): a 300 m curved road, the ego state,
/// vehicle type 2 and the peer's default cost weights. Used by fastfrenet-bench, the Google Benchmark timings and
/// the tests, so all three time and check the same thing.

#include <cstddef>

#include "fastfrenet/frame/reference_path.hpp"
#include "fastfrenet/funnel/prediction.hpp"
#include "fastfrenet/kernels/obstacles.hpp"
#include "fastfrenet/kernels/types.hpp"
#include "fastfrenet/motion/sampling.hpp"
#include "fastfrenet/motion/vehicle.hpp"

namespace fastfrenet::planner {

struct ReferenceWorkload {
  ReferencePath path;
  kernels::FrenetState state;
  SamplingSettings sampling;
  kernels::EvaluationSettings evaluation;
  VehicleParameters vehicle;
};

/// kappa(s) = 0.01 sin(2 pi s / 200), points every 0.5 m by midpoint integration of heading from (0, 0), heading 0.
std::vector<Point2> reference_road_polyline();

/// Ego at s0 = 20 m, d0 = 0.2 m, v0 = 10 m/s, a0 = 0; dt 0.1 s, T 3 s (31 points); weights lateral jerk 0.2,
/// longitudinal jerk 0.2, distance to reference 5, velocity offset 1 (12 m/s), collision probability 0.2.
ReferenceWorkload reference_workload();

/// The obstacle variant of BENCHMARK.md: obstacle k starts at s0 + 15 + 10 k with lateral offset 0, +3.5, -3.5
/// (repeating for k >= 3), drives along the road at 6 + k m/s, and is predicted at every point i of the time grid
/// with cov_xx = sigma^2, cov_yy = sigma^2 / 2, cov_xy = 0, sigma = 0.3 + 0.05 i; shape 4.5 x 1.8 m, a car.
/// Positions past the road's end continue straight along its end heading.
std::vector<PredictedObstacle> reference_predictions(const ReferenceWorkload& w, std::size_t count);
/// The same as the kernels' prepared table.
kernels::ObstacleSteps reference_obstacles(const ReferenceWorkload& w, std::size_t count);
inline constexpr double kReferenceObstacleLength = 4.5, kReferenceObstacleWidth = 1.8;

/// A road for the reference workload's funnel: three 3.5 m lanes centred on the reference path (d in [-5.25,
/// 5.25]), as lanelets every 2 m along it.
Scenario reference_road(const ReferenceWorkload& w);

}  // namespace fastfrenet::planner
