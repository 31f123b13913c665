#include "fastfrenet/workload/reference_workload.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "fastfrenet/frame/curvilinear_frame.hpp"
#include "fastfrenet/kernels/path_lookup.hpp"

namespace fastfrenet::planner {

std::vector<Point2> reference_road_polyline() {
  const double ds = 0.5, length = 300.0;
  auto kappa = [](double s) { return 0.01 * std::sin(2.0 * std::numbers::pi * s / 200.0); };
  std::vector<Point2> pts{{0.0, 0.0}};
  double x = 0.0, y = 0.0, theta = 0.0;
  const int n = static_cast<int>(length / ds);
  for (int i = 0; i < n; ++i) {
    const double s = ds * i;
    const double theta_mid = theta + 0.5 * ds * kappa(s);
    x += ds * std::cos(theta_mid);
    y += ds * std::sin(theta_mid);
    theta += ds * kappa(s + 0.5 * ds);
    pts.push_back({x, y});
  }
  return pts;
}

ReferenceWorkload reference_workload() {
  const std::vector<Point2> road = reference_road_polyline();
  ReferenceWorkload w{ReferencePath::from_polyline(road, 0.5), {}, {}, {}, VehicleParameters::bmw_320i()};
  w.state.s = 20.0;
  w.state.d = 0.2;
  w.state.s_dot = 10.0;
  w.sampling.a_max = w.vehicle.a_max;
  w.sampling.v_max = w.vehicle.v_max;
  auto& e = w.evaluation;
  e.grid.dt = w.sampling.dt;
  e.grid.points = 31;
  const double kappa0 = w.path.kappa()[static_cast<std::size_t>(w.state.s / w.path.spacing())];
  e.limits = kinematic_limits(w.vehicle, kappa0 / (1.0 - kappa0 * w.state.d));
  using soa::CostTerm;
  e.weights[CostTerm::lateral_jerk] = 0.2;
  e.weights[CostTerm::longitudinal_jerk] = 0.2;
  e.weights[CostTerm::distance_to_reference] = 5.0;
  e.weights[CostTerm::velocity_offset] = 1.0;
  e.weights[CostTerm::collision_probability] = 0.2;
  e.weights.desired_velocity = 12.0;
  return w;
}

std::vector<PredictedObstacle> reference_predictions(const ReferenceWorkload& w, std::size_t count) {
  const CurvilinearFrame frame(w.path, {.extension = CurvilinearFrame::kMaxExtension});
  const std::size_t steps = w.evaluation.grid.points;
  const double dt = w.evaluation.grid.dt;
  constexpr double kOffsets[3] = {0.0, 3.5, -3.5};
  std::vector<PredictedObstacle> out;
  for (std::size_t k = 0; k < count; ++k) {
    PredictedObstacle o;
    o.id = static_cast<ElementId>(1000 + k);
    o.type = "car";
    o.length = kReferenceObstacleLength, o.width = kReferenceObstacleWidth;
    type_properties(o.type, o.mass, o.vulnerable);
    const double s_start = w.state.s + 15.0 + 10.0 * static_cast<double>(k);
    const double speed = 6.0 + static_cast<double>(k);
    for (std::size_t i = 0; i < steps; ++i) {
      const double s = std::min(s_start + speed * dt * static_cast<double>(i), frame.s_max());
      PredictedState p;
      p.position = frame.to_cartesian(s, kOffsets[k % 3]);
      p.orientation = kernels::scalar::sample_reference(frame.view(), s, true).theta;
      const double sigma = 0.3 + 0.05 * static_cast<double>(i);
      p.cov_xx = sigma * sigma, p.cov_yy = 0.5 * sigma * sigma;
      o.states.push_back(p);
    }
    out.push_back(std::move(o));
  }
  return out;
}

kernels::ObstacleSteps reference_obstacles(const ReferenceWorkload& w, std::size_t count) {
  return to_obstacle_steps(reference_predictions(w, count), w.evaluation.grid.points);
}

Scenario reference_road(const ReferenceWorkload& w) {
  const CurvilinearFrame frame(w.path, {.extension = 0.0});
  Scenario sc;
  sc.benchmark_id = "ZAM_FastFrenetReferenceRoad-1_1_T-1";
  constexpr double kLane = 3.5;
  for (int lane = -1; lane <= 1; ++lane) {
    Lanelet l;
    l.id = 10 + lane;
    for (double s = frame.s_min();; s = std::min(s + 2.0, frame.s_max())) {
      l.left.push_back(frame.to_cartesian(s, (lane + 0.5) * kLane));
      l.right.push_back(frame.to_cartesian(s, (lane - 0.5) * kLane));
      l.center.push_back(frame.to_cartesian(s, lane * kLane));
      if (s >= frame.s_max()) break;
    }
    if (lane > -1) l.adjacent_right = Lanelet::Neighbour{10 + lane - 1, true};
    if (lane < 1) l.adjacent_left = Lanelet::Neighbour{10 + lane + 1, true};
    sc.lanelets.push_back(std::move(l));
  }
  sc.index_lanelets();
  return sc;
}

}  // namespace fastfrenet::planner
