// fastfrenet agents SCENARIO.xml: the multi-agent simulation (simulation/multi_agent.hpp). The scenario's recorded
// vehicles (all that can be agents, or those named) and its planning problems drive as FastFrenet agents; one JSON
// line per agent, then one line of totals.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "fastfrenet/behavior/behavior.hpp"
#include "fastfrenet/funnel/collision.hpp"
#include "fastfrenet/funnel/road_boundary.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/simulation/multi_agent.hpp"
#include "fastfrenet/viz/gif_writer.hpp"
#include "fastfrenet/viz/scene.hpp"
#include "json.hpp"

namespace fastfrenet::app {
namespace {

/// The first step at which a recorded drive itself leaves the road (its box across the road edge), if any: an agent
/// that goes off road where its recording did is a finding about the data more than about the planner.
std::optional<int> recording_off_road(const planner::Obstacle& o, const planner::RoadBoundary& road) {
  const auto [hl, hw] = planner::shape_half_extents(o.shape);
  auto off = [&](const planner::State& st) {
    const std::vector<double> x{st.position.x}, y{st.position.y}, h{st.orientation};
    return road.first_violation(planner::PoseSequence{x, y, h, hl, hw}).has_value();
  };
  if (o.initial && off(*o.initial)) return o.initial->time_step;
  for (const planner::State& st : o.trajectory)
    if (off(st)) return st.time_step;
  return std::nullopt;
}

/// The view that shows every agent's start and goal: its centre, and the metres across a picture of the given
/// aspect (width / height).
std::pair<planner::Point2, double> overview(const planner::Scenario& s, const std::vector<planner::AgentSpec>& agents,
                                           double aspect) {
  double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
  auto add = [&](planner::Point2 p) {
    lo_x = std::min(lo_x, p.x), hi_x = std::max(hi_x, p.x), lo_y = std::min(lo_y, p.y), hi_y = std::max(hi_y, p.y);
  };
  for (const auto& a : agents) {
    add(a.problem.initial.position);
    for (const auto& g : a.problem.goals) {
      for (const auto& shape : g.position) add(shape.centre());
      for (auto id : g.lanelets)
        if (const auto* l = s.lanelet(id); l && !l->center.empty()) add(l->center[l->center.size() / 2]);
    }
  }
  if (lo_x > hi_x) return {{0.0, 0.0}, 100.0};
  const double across = std::max({hi_x - lo_x + 20.0, (hi_y - lo_y + 20.0) * aspect, 60.0});
  return {{0.5 * (lo_x + hi_x), 0.5 * (lo_y + hi_y)}, across};
}

}  // namespace

int agents(const std::string& path, const std::vector<planner::ElementId>& obstacles, bool with_ego, int jobs,
           const planner::PlannerConfig& cfg, const std::string& render_dir) {
  namespace fs = std::filesystem;
  using S = planner::AgentStatus;
  const planner::Scenario s = planner::read_commonroad_file(path);
  const std::vector<planner::AgentSpec> specs = planner::scenario_agents(s, cfg, with_ego, obstacles);
  if (specs.empty())
    throw InvalidInput("agents: nothing to simulate: " +
                       std::string(with_ego ? "the scenario has no planning problem and no recorded vehicle that can be an agent"
                                            : "--no-ego leaves out the planning problems and no recorded vehicle can be an agent"));
  // --render: an animated GIF of the whole run, every other step, at half size (as plan --render).
  std::optional<viz::GifWriter> gif;
  planner::AgentsObserver observer;
  viz::RenderOptions options;
  const auto [centre, across] = overview(s, specs, static_cast<double>(options.width) / options.height);
  options.view_width = across;
  if (!render_dir.empty()) {
    std::error_code ec;
    fs::create_directories(render_dir, ec);
    if (ec) throw InvalidInput("--render: cannot create " + render_dir + ": " + ec.message());
    gif.emplace((fs::path(render_dir) / (safe_file_name(s.benchmark_id) + "-agents.gif")).string(), options.width / 2,
                options.height / 2, static_cast<int>(std::lround(200.0 * s.dt)));
    observer = [&, centre = centre](const planner::AgentsStepView& step) {
      if (step.step % 2 == 0) gif->add(viz::downsample(viz::render(viz::scene_from_agents(step, s, centre), options), 2));
    };
  }
  const planner::MultiAgentResult r = planner::simulate_agents(s, specs, jobs, observer);
  if (gif) gif->close();
  const std::string file = fs::path(path).filename().string();
  const planner::RoadBoundary road = planner::RoadBoundary::from_scenario(s);
  std::size_t reached = 0, between = 0, scenario_side = 0;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const planner::SimulationResult& a = r.results[i];
    std::string line = result_json(s, file, specs[i].problem, a);
    std::optional<int> recording_off;
    if (specs[i].obstacle)
      for (const planner::Obstacle& o : s.obstacles)
        if (o.id == *specs[i].obstacle) recording_off = recording_off_road(o, road);
    line.insert(1, "\"agent\": " + std::to_string(specs[i].id) + ", \"replaces\": " +
                       (specs[i].obstacle ? std::to_string(*specs[i].obstacle) : "null") + ", \"recording_off_road\": " +
                       (recording_off ? std::to_string(*recording_off) : "null") + ", ");
    std::cout << line << "\n";
    reached += a.status == S::goal_reached || a.status == S::goal_reached_faster || a.status == S::goal_reached_out_of_time;
    between += a.status == S::collision && a.message.find("with agent") != std::string::npos;
    scenario_side += a.scenario_side;
  }
  std::ostringstream o;
  o.precision(15);  // full metres-and-millimetres at UTM coordinates (6 digits lose 10 m)
  o << "{\"scenario\": " << json_string(s.benchmark_id) << ", \"agents\": " << specs.size()
    << ", \"reached\": " << reached << ", \"scenario_side\": " << scenario_side
    << ", \"collisions_between_agents\": " << between << ", \"first_step\": " << r.first_step
    << ", \"last_step\": " << r.last_step << ", \"cycles\": " << r.cycles << ", \"wall_ms\": " << r.wall_ms << "}";
  std::cout << o.str() << std::endl;
  return 0;
}

}  // namespace fastfrenet::app
