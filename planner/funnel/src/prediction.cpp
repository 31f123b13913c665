#include "fastfrenet/funnel/prediction.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "fastfrenet/kernels/errors.hpp"

namespace fastfrenet::planner {
namespace {

/// Covariance of a Gaussian with standard deviations (sl along heading, sw across) rotated by heading.
void oriented_covariance(double heading, double sl, double sw, PredictedState& p) {
  const double c = std::cos(heading), s = std::sin(heading), l2 = sl * sl, w2 = sw * sw;
  p.cov_xx = c * c * l2 + s * s * w2;
  p.cov_yy = s * s * l2 + c * c * w2;
  p.cov_xy = c * s * (l2 - w2);
}

void shape_extent(const std::vector<Shape>& shapes, double& length, double& width) {
  length = width = 0.0;
  for (const Shape& s : shapes) {
    if (s.kind == Shape::Kind::rectangle) length = std::max(length, s.length), width = std::max(width, s.width);
    else if (s.kind == Shape::Kind::circle) length = std::max(length, 2 * s.radius), width = std::max(width, 2 * s.radius);
    else {
      double lo_x = std::numeric_limits<double>::infinity(), hi_x = -lo_x, lo_y = lo_x, hi_y = -lo_x;
      for (const Point2& v : s.vertices) lo_x = std::min(lo_x, v.x), hi_x = std::max(hi_x, v.x), lo_y = std::min(lo_y, v.y), hi_y = std::max(hi_y, v.y);
      if (!s.vertices.empty()) length = std::max(length, hi_x - lo_x), width = std::max(width, hi_y - lo_y);
    }
  }
}

}  // namespace

void grown_covariance(PredictedState& p, double tau, const UncertaintyModel& u) {
  const double sl = u.sigma0 + u.growth * tau;
  oriented_covariance(p.orientation, sl, u.lateral_ratio * sl, p);
}

void type_properties(const std::string& type, double& mass, bool& vulnerable) {
  vulnerable = type == "pedestrian" || type == "bicycle" || type == "motorcycle";
  if (type == "pedestrian") mass = 75.0;
  else if (type == "bicycle") mass = 90.0;
  else if (type == "motorcycle") mass = 250.0;
  else if (type == "truck" || type == "bus") mass = 15000.0;
  else if (type == "priorityVehicle") mass = 2500.0;
  else if (type == "building" || type == "pillar" || type == "median_strip" || type == "constructionZone" ||
           type == "roadBoundary")
    mass = 1e5;  // fixed infrastructure: a wall, in effect
  else mass = 1500.0;  // car, parkedVehicle, taxi, unknown
}

std::vector<std::optional<PredictedState>> constant_turn_rate(const State& s, int step, std::size_t steps,
                                                              double dt, const UncertaintyModel& u) {
  std::vector<std::optional<PredictedState>> out(steps);
  for (std::size_t i = 0; i < steps; ++i) {
    const int k = step + static_cast<int>(i);
    if (k < s.time_step) continue;
    const double tau = (k - s.time_step) * dt, w = s.yaw_rate, th = s.orientation, v = s.velocity;
    PredictedState p;
    if (std::abs(w) < 1e-6) {
      p.position = {s.position.x + v * tau * std::cos(th), s.position.y + v * tau * std::sin(th)};
    } else {
      p.position = {s.position.x + v / w * (std::sin(th + w * tau) - std::sin(th)),
                    s.position.y + v / w * (std::cos(th) - std::cos(th + w * tau))};
    }
    p.orientation = th + w * tau;
    grown_covariance(p, tau, u);
    out[i] = p;
  }
  return out;
}

std::vector<std::optional<PredictedState>> predict_along_plan(std::span<const CartesianState> plan, std::size_t first,
                                                              std::size_t steps, double dt, const UncertaintyModel& u) {
  if (plan.empty() || first >= plan.size()) throw InvalidInput("prediction: the plan has no state at the current step");
  std::vector<std::optional<PredictedState>> out(steps);
  const CartesianState& last = plan.back();
  for (std::size_t i = 0; i < steps; ++i) {
    PredictedState p;
    if (first + i < plan.size()) {
      const CartesianState& c = plan[first + i];
      p.position = {c.x, c.y}, p.orientation = c.heading;
    } else {  // beyond the plan: on at its last velocity
      const double tau = static_cast<double>(first + i - (plan.size() - 1)) * dt, v = std::max(0.0, last.velocity);
      p.position = {last.x + v * tau * std::cos(last.heading), last.y + v * tau * std::sin(last.heading)};
      p.orientation = last.heading;
    }
    grown_covariance(p, static_cast<double>(i) * dt, u);
    out[i] = p;
  }
  return out;
}

std::vector<PredictedObstacle> predict_from_scenario(const Scenario& scenario, int step, std::size_t steps,
                                                     const UncertaintyModel& u, PredictionSource source) {
  if (!(std::isfinite(u.sigma0) && u.sigma0 > 0.0 && std::isfinite(u.growth) && u.growth >= 0.0 &&
        std::isfinite(u.lateral_ratio) && u.lateral_ratio > 0.0))
    throw InvalidInput("prediction: sigma0 and lateral_ratio must be > 0 and growth >= 0");
  std::vector<PredictedObstacle> out;
  const double dt = scenario.dt;
  for (const Obstacle& o : scenario.obstacles) {
    if (o.role != Obstacle::Role::static_obstacle && o.role != Obstacle::Role::dynamic_obstacle) continue;
    PredictedObstacle p;
    p.id = o.id;
    p.type = o.type;
    type_properties(o.type, p.mass, p.vulnerable);
    shape_extent(o.shape, p.length, p.width);
    if (o.role == Obstacle::Role::dynamic_obstacle && o.prediction == Obstacle::Prediction::none && o.initial) {
      p.states = constant_turn_rate(*o.initial, step, steps, dt, u);
    } else if (source == PredictionSource::present && o.role == Obstacle::Role::dynamic_obstacle &&
               o.prediction == Obstacle::Prediction::trajectory) {
      // Causal: what is seen now, moved on at its speed and the turn rate of its last step.
      std::optional<State> now = o.state_at(step);
      if (!now) continue;  // not there (yet): nothing a real sensor would report
      if (const std::optional<State> before = o.state_at(step - 1))
        now->yaw_rate = std::remainder(now->orientation - before->orientation, 2.0 * std::numbers::pi) / dt;
      now->time_step = step;
      p.states = constant_turn_rate(*now, step, steps, dt, u);
    } else {
      p.states.resize(steps);
      for (std::size_t i = 0; i < steps; ++i) {
        const int k = step + static_cast<int>(i);
        const double t = static_cast<double>(i) * dt;
        const double sl = o.role == Obstacle::Role::static_obstacle ? u.sigma0 : u.sigma0 + u.growth * t;
        if (o.prediction == Obstacle::Prediction::occupancy_set) {
          const std::vector<Shape> region = o.occupancy_at(k);
          if (region.empty()) continue;
          PredictedState ps;
          double length, width;
          Point2 c{};
          for (const Shape& s : region) c.x += s.centre().x, c.y += s.centre().y;
          ps.position = {c.x / static_cast<double>(region.size()), c.y / static_cast<double>(region.size())};
          shape_extent(region, length, width);
          // The region's extent beyond the obstacle's own size spreads the position: a uniform spread over a
          // width w has standard deviation w / sqrt(12).
          const double spread_x = std::max(0.0, length - p.length) / std::sqrt(12.0);
          const double spread_y = std::max(0.0, width - p.width) / std::sqrt(12.0);
          ps.orientation = region.front().kind == Shape::Kind::rectangle ? region.front().orientation : 0.0;
          oriented_covariance(0.0, std::hypot(sl, spread_x), std::hypot(u.lateral_ratio * sl, spread_y), ps);
          p.states[i] = ps;
          continue;
        }
        const std::optional<State> s = o.state_at(k);
        if (!s) continue;
        PredictedState ps;
        ps.position = s->position;
        ps.orientation = s->orientation;
        oriented_covariance(s->orientation, sl, u.lateral_ratio * sl, ps);
        p.states[i] = ps;
      }
    }
    out.push_back(std::move(p));
  }
  return out;
}

kernels::ObstacleSteps to_obstacle_steps(const std::vector<PredictedObstacle>& obstacles, std::size_t steps) {
  kernels::ObstacleSteps o;
  o.resize(obstacles.size(), steps);
  for (const PredictedObstacle& p : obstacles) o.ids.push_back(p.id);  // errors name obstacles by id
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    const PredictedObstacle& p = obstacles[k];
    if (p.states.size() != steps)
      throw InvalidInput("prediction of obstacle " + std::to_string(p.id) + " has " + std::to_string(p.states.size()) +
                         " steps, the horizon " + std::to_string(steps));
    for (std::size_t i = 0; i < steps; ++i)
      if (p.states[i]) o.set(k, i, p.states[i]->position.x, p.states[i]->position.y, p.states[i]->cov_xx,
                             p.states[i]->cov_xy, p.states[i]->cov_yy);
  }
  try {
    o.prepare();
  } catch (const InvalidInput& e) {
    throw InvalidInput(std::string("prediction: ") + e.what());
  }
  return o;
}

}  // namespace fastfrenet::planner
