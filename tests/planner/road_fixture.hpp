#pragma once
// Roads and recorded cars built in code for the closed-loop tests (straight lanes along +x, 3.5 m wide).

#include <vector>

#include "fastfrenet/planner/scenario.hpp"

namespace fastfrenet::test {

/// One lane along +x between y0 and y0 + 3.5, cut into lanelets at x_breaks (ids first_id, first_id + 1, ...,
/// chained by successor and predecessor).
inline std::vector<planner::Lanelet> straight_lane(planner::ElementId first_id, const std::vector<double>& x_breaks,
                                                   double y0) {
  std::vector<planner::Lanelet> out;
  for (std::size_t i = 0; i + 1 < x_breaks.size(); ++i) {
    planner::Lanelet l;
    l.id = first_id + static_cast<planner::ElementId>(i);
    const double a = x_breaks[i], b = x_breaks[i + 1];
    l.right = {{a, y0}, {b, y0}}, l.left = {{a, y0 + 3.5}, {b, y0 + 3.5}}, l.center = {{a, y0 + 1.75}, {b, y0 + 1.75}};
    if (i + 2 < x_breaks.size()) l.successors = {l.id + 1};
    if (i > 0) l.predecessors = {l.id - 1};
    out.push_back(l);
  }
  return out;
}

/// A car (4.5 m x 1.8 m) recorded at constant speed v along y from x0, at steps 0 .. steps (dt 0.1 s).
inline planner::Obstacle recorded_car(planner::ElementId id, double x0, double y, double v, int steps) {
  planner::Obstacle car;
  car.id = id, car.role = planner::Obstacle::Role::dynamic_obstacle, car.type = "car";
  planner::Shape box;
  box.kind = planner::Shape::Kind::rectangle, box.length = 4.5, box.width = 1.8;
  car.shape = {box};
  car.prediction = planner::Obstacle::Prediction::trajectory;
  for (int k = 0; k <= steps; ++k) {
    planner::State st;
    st.time_step = k, st.position = {x0 + 0.1 * v * k, y}, st.velocity = v;
    if (k == 0) car.initial = st;
    else car.trajectory.push_back(st);
  }
  return car;
}

}  // namespace fastfrenet::test
