// fastfrenet info SCENARIO.xml: what the reader found, as one JSON object.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "fastfrenet/scenario/routing.hpp"
#include "json.hpp"
#include "commands.hpp"

namespace ff = fastfrenet;

namespace fastfrenet::app {

int info(const std::string& path) {
  const ff::planner::Scenario s = ff::planner::read_commonroad_file(path);
  using R = ff::planner::Obstacle::Role;
  std::ostringstream o;
  o.precision(15);  // full metres-and-millimetres at UTM coordinates (6 digits lose 10 m)
  o << "{\"version\": " << json_string(s.version) << ", \"benchmark_id\": " << json_string(s.benchmark_id)
    << ", \"dt\": " << s.dt << ", \"lanelets\": " << s.lanelets.size()
    << ", \"static_obstacles\": " << s.count(R::static_obstacle)
    << ", \"dynamic_obstacles\": " << s.count(R::dynamic_obstacle)
    << ", \"environment_obstacles\": " << s.count(R::environment) << ", \"phantom_obstacles\": " << s.count(R::phantom)
    << ", \"traffic_signs\": " << s.traffic_signs.size() << ", \"traffic_lights\": " << s.traffic_lights.size()
    << ", \"intersections\": " << s.intersections << ", \"speed_limits\": [";
  {
    std::vector<double> limits;  // every distinct limit that governs some lanelet
    for (const auto& l : s.lanelets) {
      const ff::planner::ElementId id = l.id;
      if (const auto v = s.speed_limit(std::span(&id, 1))) limits.push_back(std::round(*v * 100.0) / 100.0);
    }
    std::sort(limits.begin(), limits.end());
    limits.erase(std::unique(limits.begin(), limits.end()), limits.end());
    for (std::size_t i = 0; i < limits.size(); ++i) o << (i ? ", " : "") << limits[i];
  }
  o << "], \"planning_problems\": [";
  for (std::size_t i = 0; i < s.planning_problems.size(); ++i) {
    const auto& p = s.planning_problems[i];
    o << (i ? ", " : "") << "{\"id\": " << p.id << ", \"goal_states\": " << p.goals.size()
      << ", \"initial_time_step\": " << p.initial.time_step << ", \"route_lanelets\": [";
    if (const auto route = ff::planner::plan_route(s, p))
      for (std::size_t k = 0; k < route->lanelets.size(); ++k) o << (k ? ", " : "") << route->lanelets[k];
    o << "]}";
  }
  o << "], \"warnings\": [";
  for (std::size_t i = 0; i < s.warnings.size(); ++i) o << (i ? ", " : "") << json_string(s.warnings[i]);
  o << "]}";
  std::cout << o.str() << "\n";
  return 0;
}

}  // namespace fastfrenet::app
