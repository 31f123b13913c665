// fastfrenet: the command-line front end. Subcommands so far:
//   fastfrenet info SCENARIO.xml   JSON summary of a CommonRoad scenario (exit 1 with a readable error otherwise)
//   fastfrenet plan SCENARIO.xml   closed-loop planning of every planning problem: one JSON object per problem
//                                  (status, message, steps, final state, cycle times)
//   fastfrenet evaluate FILES_OR_DIRS... [--jobs N] [--out DIR]
//                                  the closed loop over many scenarios in parallel (one task per planning problem,
//                                  results independent of N); DIR/summary.json, one JSON per problem, and a
//                                  CommonRoad solution file per problem that reached its goal

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <vector>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/executor.hpp"
#include "fastfrenet/planner/closed_loop.hpp"
#include "fastfrenet/planner/config.hpp"
#include "fastfrenet/planner/solution.hpp"
#include "fastfrenet/planner/routing.hpp"
#include "fastfrenet/planner/scenario.hpp"

namespace ff = fastfrenet;

namespace {

std::string json_string(const std::string& s) {
  std::ostringstream o;
  o << '"';
  for (const unsigned char c : s) {
    if (c == '"' || c == '\\') o << '\\' << c;
    else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o << buf;
    } else o << c;
  }
  o << '"';
  return o.str();
}

int info(const std::string& path) {
  const ff::planner::Scenario s = ff::planner::read_commonroad_file(path);
  using R = ff::planner::Obstacle::Role;
  std::ostringstream o;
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

/// Median and maximum of a per-cycle quantity.
std::string stats_json(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  std::ostringstream o;
  o << "{\"median\": " << (v.empty() ? 0.0 : v[v.size() / 2]) << ", \"max\": " << (v.empty() ? 0.0 : v.back()) << "}";
  return o.str();
}

std::string result_json(const ff::planner::Scenario& s, const std::string& file,
                        const ff::planner::PlanningProblem& problem, const ff::planner::SimulationResult& r) {
  std::vector<double> total, kernel, obstacles, order, funnel;
  for (const auto& c : r.cycles)
    total.push_back(c.total_ms), kernel.push_back(c.kernel_ms), obstacles.push_back(c.obstacles_ms),
        order.push_back(c.order_ms), funnel.push_back(c.funnel_ms);
  const auto& last = r.ego.back();
  std::ostringstream o;
  o << "{\"file\": " << json_string(file) << ", \"scenario\": " << json_string(s.benchmark_id)
    << ", \"problem\": " << problem.id << ", \"status\": " << json_string(std::string(ff::planner::status_name(r.status)))
    << ", \"message\": " << json_string(r.message) << ", \"final_step\": " << r.final_step
    << ", \"final_time\": " << r.final_step * s.dt << ", \"cycles\": " << r.cycles.size()
    << ", \"final_state\": {\"x\": " << last.position.x << ", \"y\": " << last.position.y
    << ", \"velocity\": " << last.velocity << "}, \"cycle_ms\": {\"total\": " << stats_json(total)
    << ", \"kernel\": " << stats_json(kernel) << ", \"obstacles\": " << stats_json(obstacles)
    << ", \"order\": " << stats_json(order) << ", \"funnel\": " << stats_json(funnel) << "}}";
  return o.str();
}

bool reached(ff::planner::AgentStatus s) {
  using S = ff::planner::AgentStatus;
  return s == S::goal_reached || s == S::goal_reached_faster || s == S::goal_reached_out_of_time;
}

int evaluate(const std::vector<std::string>& inputs, int jobs, const std::string& out_dir,
             const ff::planner::PlannerConfig& cfg) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  for (const auto& in : inputs) {
    if (fs::is_directory(in)) {
      for (const auto& e : fs::directory_iterator(in))
        if (e.path().extension() == ".xml") files.push_back(e.path().string());
    } else if (fs::exists(in)) {
      files.push_back(in);
    } else {
      throw ff::InvalidInput("evaluate: no such file or directory '" + in + "'");
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw ff::InvalidInput("evaluate: no .xml scenario files given");
  fs::create_directories(out_dir);
  struct Task {
    std::string file;
    std::size_t problem;  // index in the scenario (SIZE_MAX: the file could not be read)
  };
  std::vector<Task> tasks;
  std::vector<std::string> read_errors(files.size());
  for (std::size_t f = 0; f < files.size(); ++f) {
    try {
      const auto s = ff::planner::read_commonroad_file(files[f]);
      if (s.planning_problems.empty()) read_errors[f] = "no planning problem";
      for (std::size_t p = 0; p < s.planning_problems.size(); ++p) tasks.push_back({files[f], p});
    } catch (const ff::InvalidInput& e) {
      read_errors[f] = e.what();
    }
  }
  std::vector<std::string> json(tasks.size()), status(tasks.size());
  std::atomic<std::size_t> done{0}, next{0};
  const ff::kernels::Executor executor(jobs);
  // One block per thread, each taking the next task from a shared counter: planning problems differ in length by
  // orders of magnitude, so static ranges would leave threads idle. Results go to their task's index.
  const auto workers = static_cast<std::size_t>(executor.threads());
  executor.for_blocks(workers, 1, [&](std::size_t, std::size_t) {
    for (std::size_t t; (t = next++) < tasks.size();) {
      const auto s = ff::planner::read_commonroad_file(tasks[t].file);
      const auto& problem = s.planning_problems[tasks[t].problem];
      const auto r = ff::planner::simulate(s, problem, cfg);
      const std::string name = fs::path(tasks[t].file).stem().string() + "-" + std::to_string(problem.id);
      json[t] = result_json(s, fs::path(tasks[t].file).filename().string(), problem, r);
      status[t] = std::string(ff::planner::status_name(r.status));
      std::ofstream(fs::path(out_dir) / (name + ".json")) << json[t] << "\n";
      if (reached(r.status)) {
        ff::planner::SolutionTrajectory traj{problem.id, {}};
        const double wheelbase = cfg.vehicle.wheelbase();
        for (std::size_t i = 0; i < r.ego.size(); ++i)
          traj.states.push_back({r.ego[i].time_step, r.ego[i].position.x, r.ego[i].position.y,
                                 std::atan(wheelbase * r.ego_curvature[i]), r.ego[i].velocity, r.ego[i].orientation});
        try {
          std::ofstream(fs::path(out_dir) / (name + ".solution.xml")) << ff::planner::write_solution(s, std::span(&traj, 1));
        } catch (const ff::InvalidInput& e) {
          std::cerr << "fastfrenet evaluate: " << name << ": no solution file: " << e.what() << "\n";
        }
      }
      const std::size_t n = ++done;
      std::fprintf(stderr, "\r[%-40s] %zu/%zu", std::string(40 * n / tasks.size(), '#').c_str(), n, tasks.size());
    }
  });
  std::fprintf(stderr, "\n");
  std::map<std::string, std::size_t> by_status;
  std::size_t successes = 0;
  for (const auto& st : status) ++by_status[st], successes += st.rfind("goal_reached", 0) == 0;
  std::ostringstream o;
  o << "{\"scenarios\": " << tasks.size() << ", \"unreadable\": [";
  bool first = true;
  for (std::size_t f = 0; f < files.size(); ++f)
    if (!read_errors[f].empty())
      o << (first ? "" : ", ") << "{\"file\": " << json_string(files[f]) << ", \"error\": " << json_string(read_errors[f]) << "}",
          first = false;
  o << "], \"by_status\": {";
  first = true;
  for (const auto& [k, v] : by_status) o << (first ? "" : ", ") << json_string(k) << ": " << v, first = false;
  o << "}, \"success_rate\": " << (tasks.empty() ? 0.0 : static_cast<double>(successes) / static_cast<double>(tasks.size()))
    << ", \"results\": [\n";
  for (std::size_t t = 0; t < json.size(); ++t) o << "  " << json[t] << (t + 1 < json.size() ? ",\n" : "\n");
  o << "]}\n";
  std::ofstream(fs::path(out_dir) / "summary.json") << o.str();
  std::printf("| status | count | share |\n|---|---|---|\n");
  for (const auto& [k, v] : by_status)
    std::printf("| %s | %zu | %.1f %% |\n", k.c_str(), v, 100.0 * static_cast<double>(v) / static_cast<double>(tasks.size()));
  std::printf("success (goal region reached): %zu of %zu = %.1f %%\n", successes, tasks.size(),
              100.0 * static_cast<double>(successes) / static_cast<double>(tasks.size()));
  return 0;
}

int plan(const std::string& path, const ff::planner::PlannerConfig& cfg) {
  const ff::planner::Scenario s = ff::planner::read_commonroad_file(path);
  for (const auto& problem : s.planning_problems) {
    const auto r = ff::planner::simulate(s, problem, cfg);
    std::vector<double> cycle_ms;
    for (const auto& c : r.cycles) cycle_ms.push_back(c.total_ms);
    std::sort(cycle_ms.begin(), cycle_ms.end());
    const double median = cycle_ms.empty() ? 0.0 : cycle_ms[cycle_ms.size() / 2];
    const double worst = cycle_ms.empty() ? 0.0 : cycle_ms.back();
    const auto& last = r.ego.back();
    std::cout << "{\"scenario\": " << json_string(s.benchmark_id) << ", \"problem\": " << problem.id
              << ", \"status\": " << json_string(std::string(ff::planner::status_name(r.status)))
              << ", \"message\": " << json_string(r.message) << ", \"final_step\": " << r.final_step
              << ", \"cycles\": " << r.cycles.size() << ", \"final_state\": {\"x\": " << last.position.x
              << ", \"y\": " << last.position.y << ", \"velocity\": " << last.velocity
              << "}, \"cycle_ms\": {\"median\": " << median << ", \"max\": " << worst << "}}" << std::endl;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string usage =
      "usage: fastfrenet info SCENARIO.xml | fastfrenet plan SCENARIO.xml [--config FILE] |\n"
      "       fastfrenet evaluate FILES_OR_DIRS... [--jobs N] [--out DIR] [--config FILE]";
  if (argc < 2) {
    std::cerr << usage << "\n";
    return 2;
  }
  const std::string cmd = argv[1];
  try {
    if (cmd == "info") {
      if (argc != 3) {
        std::cerr << usage << "\n";
        return 2;
      }
      return info(argv[2]);
    }
    if (cmd == "plan" || cmd == "evaluate") {
      std::vector<std::string> inputs;
      int jobs = 0;
      std::string out = "evaluation";
      ff::planner::PlannerConfig cfg = ff::planner::PlannerConfig::defaults();
      for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        const bool takes_value = a == "--config" || (cmd == "evaluate" && (a == "--jobs" || a == "--out"));
        if (takes_value && i + 1 >= argc) {
          std::cerr << "fastfrenet: missing value after " << a << "\n" << usage << "\n";
          return 2;
        }
        if (a == "--config") {
          cfg = ff::planner::load_planner_config_file(argv[++i]);
        } else if (cmd == "evaluate" && a == "--jobs") {
          try {
            jobs = std::stoi(argv[++i]);
          } catch (const std::exception&) {
            jobs = -1;
          }
          if (jobs < 0) {
            std::cerr << "fastfrenet: --jobs needs a number >= 0 (0: all cores)\n";
            return 2;
          }
        } else if (cmd == "evaluate" && a == "--out") {
          out = argv[++i];
        } else if (a.rfind("--", 0) == 0) {
          std::cerr << "fastfrenet: unknown option '" << a << "'\n" << usage << "\n";
          return 2;
        } else {
          inputs.push_back(a);
        }
      }
      if (inputs.empty() || (cmd == "plan" && inputs.size() != 1)) {
        std::cerr << usage << "\n";
        return 2;
      }
      return cmd == "plan" ? plan(inputs.front(), cfg) : evaluate(inputs, jobs, out, cfg);
    }
    std::cerr << "fastfrenet: unknown command '" << cmd << "'\n" << usage << "\n";
    return 2;
  } catch (const ff::InvalidInput& e) {
    std::cerr << "fastfrenet: " << e.what() << "\n";
    return 1;
  }
}
