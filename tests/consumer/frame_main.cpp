// A planner of its own that embeds only the kernel and the frame layers (fastfrenet::kernels, fastfrenet::frame,
// fastfrenet::motion): no CommonRoad, no YAML, no pictures. It fits a reference path to a curved centre line, puts
// a Cartesian ego state into the Frenet frame, samples, evaluates, orders, and maps the best trajectory's first
// point back to Cartesian coordinates.
#include <cmath>
#include <cstdio>
#include <vector>

#include "fastfrenet/frame/curvilinear_frame.hpp"
#include "fastfrenet/frame/spline_fit.hpp"
#include "fastfrenet/kernels/evaluate.hpp"
#include "fastfrenet/kernels/ordering.hpp"
#include "fastfrenet/motion/sampling.hpp"
#include "fastfrenet/motion/vehicle.hpp"

int main() {
  namespace ff = fastfrenet;
  std::vector<ff::planner::Point2> centre_line;
  for (int i = 0; i <= 200; ++i) {  // a 100 m arc of radius 200 m, a point every 0.5 m
    const double phi = 0.5 * i / 200.0;
    centre_line.push_back({200.0 * std::sin(phi), 200.0 * (1.0 - std::cos(phi))});
  }
  const auto fit = ff::planner::fit_reference_path(centre_line);
  const ff::planner::CurvilinearFrame frame(fit.path);
  const ff::planner::CartesianState ego{.x = 20.0, .y = 1.3, .heading = 0.1, .velocity = 10.0};
  const auto x0 = frame.to_frenet(ego);

  ff::planner::SamplingSettings sampling;
  ff::soa::TrajectoryBatch batch;
  ff::planner::fill_batch(ff::planner::reference_grid(2, x0, sampling), x0, sampling, batch);
  ff::kernels::EvaluationSettings settings;
  settings.limits = ff::planner::kinematic_limits(ff::planner::VehicleParameters::bmw_320i(), ego.curvature);
  settings.weights[ff::soa::CostTerm::lateral_jerk] = 0.2;  // back to the centre line smoothly, at 12 m/s
  settings.weights[ff::soa::CostTerm::distance_to_reference] = 5.0;
  settings.weights[ff::soa::CostTerm::velocity_offset] = 1.0;
  settings.weights.desired_velocity = 12.0;
  ff::kernels::evaluate(batch, frame.view(), settings, {ff::kernels::Precision::float32, ff::kernels::best_isa()});
  std::vector<std::uint32_t> order;
  ff::kernels::order_trajectories(batch, order);
  if (order.size() != 800 || !batch.feasible[order[0]] || !(batch.total_cost[order[0]] > 0.0)) return 1;
  const auto start = frame.to_cartesian(x0);
  if (std::abs(start.x - ego.x) > 1e-6 || std::abs(start.y - ego.y) > 1e-6) return 2;
  std::printf("consumer-frame: fit within %.3f m, ego at s %.2f d %.2f, %zu trajectories, best cost %.4f\n",
              fit.max_deviation, x0.s, x0.d, order.size(), batch.total_cost[order[0]]);
  return 0;
}
