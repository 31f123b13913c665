// fastfrenet evaluate: the closed loop over many scenarios in parallel (one task per planning problem, results
// independent of the thread count), with a progress bar, summary.json, per-problem JSON and solution files.

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/executor.hpp"
#include "fastfrenet/scenario/solution.hpp"
#include "json.hpp"
#include "summary.hpp"

namespace ff = fastfrenet;

namespace fastfrenet::app {
namespace {

/// Set by SIGINT/SIGTERM during evaluate: no new task starts, the running ones finish, the summary is written.
std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) { g_interrupted = true; }

bool reached(ff::planner::AgentStatus s) {
  using S = ff::planner::AgentStatus;
  return s == S::goal_reached || s == S::goal_reached_faster || s == S::goal_reached_out_of_time;
}

/// Writes `content` to `path` atomically: a temporary file beside it, checked, then renamed over it, so an
/// interrupted run leaves the old file or the new one, never a torn one. Throws InvalidInput naming the file.
void write_file(const std::filesystem::path& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (f) f << content;
    if (f) f.flush();
    if (!f) {
      std::error_code ignored;
      fs::remove(tmp, ignored);
      throw InvalidInput("evaluate: cannot write " + path.string());
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw InvalidInput("evaluate: cannot write " + path.string() + ": " + ec.message());
}

/// One row per planning cycle: what was decided and how long each stage took.
void write_cycles_csv(const std::string& path, const planner::SimulationResult& r) {
  std::ostringstream f;
  f << "step,outcome,trajectories,feasible,checked,target_speed,speed_reason,leader,total_ms,kernel_ms,obstacles_ms,"
       "order_ms,funnel_ms,finer_sampling,phantoms,risk,predictions_ms,continued_plan,emergency_braking,"
       "rejected_collision,rejected_road";
  for (std::size_t c = 0; c < soa::kNumChecks; ++c) f << ",infeasible_" << soa::check_name(static_cast<soa::Check>(c));
  f << ",goal_reaching,goal_search_finer,kinematics_relaxed\n";
  for (const auto& c : r.cycles) {
    f << c.step << ',' << planner::outcome_name(c.outcome) << ',' << c.trajectories << ',' << c.feasible << ','
      << c.checked << ',' << c.target_speed << ',' << planner::speed_reason_name(c.speed_reason) << ','
      << (c.leader ? std::to_string(*c.leader) : "") << ',' << c.total_ms << ',' << c.kernel_ms << ','
      << c.obstacles_ms << ',' << c.order_ms << ',' << c.funnel_ms << ',' << (c.finer_sampling ? 1 : 0) << ','
      << c.phantoms << ',' << c.risk << ',' << c.predictions_ms << ',' << (c.continued_plan ? 1 : 0) << ','
      << c.emergency_braking << ',' << c.rejected_collision << ',' << c.rejected_road;
    for (std::size_t n : c.infeasible_by_check) f << ',' << n;
    f << ',' << (c.goal_reaching ? 1 : 0) << ',' << (c.goal_search_finer ? 1 : 0) << ',' << (c.kinematics_relaxed ? 1 : 0)
      << '\n';
  }
  write_file(path, f.str());
}

}  // namespace

std::string result_json(const ff::planner::Scenario& s, const std::string& file,
                        const ff::planner::PlanningProblem& problem, const ff::planner::SimulationResult& r) {
  std::vector<double> total, kernel, obstacles, order, funnel, predictions;
  for (const auto& c : r.cycles)
    total.push_back(c.total_ms), kernel.push_back(c.kernel_ms), obstacles.push_back(c.obstacles_ms),
        order.push_back(c.order_ms), funnel.push_back(c.funnel_ms), predictions.push_back(c.predictions_ms);
  const auto& last = r.ego.back();
  std::ostringstream o;
  o.precision(15);  // full metres-and-millimetres at UTM coordinates (6 digits lose 10 m)
  o << "{\"file\": " << json_string(file) << ", \"scenario\": " << json_string(s.benchmark_id)
    << ", \"problem\": " << problem.id << ", \"status\": " << json_string(std::string(ff::planner::status_name(r.status)))
    << ", \"message\": " << json_string(r.message) << ", \"final_step\": " << r.final_step
    << ", \"final_time\": " << r.final_step * s.dt << ", \"cycles\": " << r.cycles.size()
    << ", \"route_replans\": " << r.route_replans << ", \"route_switches\": " << r.route_switches
    << ", \"scenario_side\": " << (r.scenario_side ? "true" : "false")
    << ", \"red_light_passed_cycles\": "
    << std::count_if(r.cycles.begin(), r.cycles.end(),
                     [](const auto& c) { return c.speed_reason == planner::SpeedReason::red_light_passed; })
    << ", \"final_state\": {\"x\": " << last.position.x << ", \"y\": " << last.position.y
    << ", \"velocity\": " << last.velocity << "}, \"cycle_ms\": {\"total\": " << stats_json(total)
    << ", \"kernel\": " << stats_json(kernel) << ", \"obstacles\": " << stats_json(obstacles)
    << ", \"predictions\": " << stats_json(predictions)
    << ", \"order\": " << stats_json(order) << ", \"funnel\": " << stats_json(funnel) << "}, \"outcomes\": {";
  // Cycles per funnel outcome: how often the planner fell back to an emergency or least-infeasible trajectory.
  std::map<std::string, std::size_t> outcomes;
  for (const auto& c : r.cycles) ++outcomes[std::string(planner::outcome_name(c.outcome))];
  bool first = true;
  for (const auto& [k, v] : outcomes) o << (first ? "" : ", ") << json_string(k) << ": " << v, first = false;
  o << "}}";
  return o.str();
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
  // The same file given twice (or through a folder and by name) runs once.
  for (auto& f : files) {
    std::error_code canon;
    const fs::path c = fs::weakly_canonical(f, canon);
    if (!canon) f = c.string();
  }
  std::sort(files.begin(), files.end());
  files.erase(std::unique(files.begin(), files.end()), files.end());
  if (files.empty()) throw ff::InvalidInput("evaluate: no .xml scenario files given");
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw ff::InvalidInput("evaluate: cannot create the output folder " + out_dir + ": " + ec.message());
  // A folder that takes no files fails here, not silently after the run; a summary of an earlier run does not stay
  // beside the new results.
  write_file(fs::path(out_dir) / ".fastfrenet-write-check", "");
  fs::remove(fs::path(out_dir) / ".fastfrenet-write-check", ec);
  fs::remove(fs::path(out_dir) / "summary.json", ec);
  // Output names: the file's stem; files of the same name in different folders get ~1, ~2, ... in input order.
  std::map<std::string, int> stem_count, stem_seen;
  for (const auto& f : files) ++stem_count[fs::path(f).stem().string()];
  std::map<std::string, std::string> output_stem;
  for (const auto& f : files) {
    const std::string stem = fs::path(f).stem().string();
    output_stem[f] = stem_count[stem] > 1 ? stem + "~" + std::to_string(++stem_seen[stem]) : stem;
  }
  struct Task {
    std::string file;
    std::size_t problem;  // index in the scenario (SIZE_MAX: the file could not be read)
    ff::planner::ElementId id;  // the planning problem's id
  };
  std::vector<Task> tasks;
  std::vector<std::string> read_errors(files.size());
  for (std::size_t f = 0; f < files.size(); ++f) {
    try {
      const auto s = ff::planner::read_commonroad_file(files[f]);
      if (s.planning_problems.empty()) read_errors[f] = "no planning problem";
      for (std::size_t p = 0; p < s.planning_problems.size(); ++p) tasks.push_back({files[f], p, s.planning_problems[p].id});
    } catch (const ff::InvalidInput& e) {
      read_errors[f] = e.what();
    }
  }
  std::vector<std::string> json(tasks.size()), status(tasks.size());
  std::vector<char> scenario_side(tasks.size(), 0);
  std::atomic<std::size_t> done{0}, next{0};
  std::signal(SIGINT, on_interrupt), std::signal(SIGTERM, on_interrupt);
  const ff::kernels::Executor executor(jobs);
  // One block per thread, each taking the next task from a shared counter: planning problems differ in length by
  // orders of magnitude, so static ranges would leave threads idle. Results go to their task's index.
  const auto workers = static_cast<std::size_t>(executor.threads());
  executor.for_blocks(workers, 1, [&](std::size_t, std::size_t) {
    for (std::size_t t; !g_interrupted && (t = next++) < tasks.size();) {
      // Each task on its own: whatever it throws (a file gone since it was listed, memory, a fault of the
      // simulation) ends that problem with status error and the reason; the others complete.
      const std::string name = output_stem.at(tasks[t].file) + "-" + std::to_string(tasks[t].id);
      // A solution file of an earlier run into the same folder must not stand beside this run's result (the
      // official check would judge it as this run's): only a run that writes one leaves one.
      std::error_code stale;
      fs::remove(fs::path(out_dir) / (name + ".solution.xml"), stale);
      try {
      const auto s = ff::planner::read_commonroad_file(tasks[t].file);
      const auto& problem = s.planning_problems[tasks[t].problem];
      const auto r = ff::planner::simulate(s, problem, cfg);
      json[t] = result_json(s, fs::path(tasks[t].file).filename().string(), problem, r);
      status[t] = std::string(ff::planner::status_name(r.status));
      scenario_side[t] = r.scenario_side;
      write_file(fs::path(out_dir) / (name + ".json"), json[t] + "\n");
      write_cycles_csv((fs::path(out_dir) / (name + ".cycles.csv")).string(), r);
      // A KS solution file for a run that reached its goal region, when the ego moved by the KS model (its states
      // are the model's: centre position and its steering angle); perfect tracking writes none.
      if (reached(r.status) && cfg.tracking == ff::planner::PlannerConfig::Tracking::single_track) {
        ff::planner::SolutionTrajectory traj{problem.id, {}};
        for (std::size_t i = 0; i < r.ego.size(); ++i)
          traj.states.push_back({r.ego[i].time_step, r.ego[i].position.x, r.ego[i].position.y, r.ego_steering[i],
                                 r.ego[i].velocity, r.ego[i].orientation});
        double planning_s = 0.0;
        for (const auto& c : r.cycles) planning_s += 1e-3 * c.total_ms;
        try {
          write_file(fs::path(out_dir) / (name + ".solution.xml"),
                     ff::planner::write_solution(s, std::span(&traj, 1), "SM1", std::max(planning_s, 1e-6)));
        } catch (const ff::InvalidInput& e) {
          std::cerr << "fastfrenet evaluate: " << name << ": no solution file: " << e.what() << "\n";
        }
      }
      } catch (const std::exception& e) {
        const std::string file = fs::path(tasks[t].file).filename().string();
        json[t] = "{\"file\": " + json_string(file) + ", \"problem\": " + std::to_string(tasks[t].id) +
                  ", \"status\": \"error\", \"message\": " +
                  json_string(std::string("the task failed: ") + e.what()) + ", \"scenario_side\": false}";
        status[t] = "error";
        scenario_side[t] = 0;
        try {
          write_file(fs::path(out_dir) / (name + ".json"), json[t] + "\n");
        } catch (const std::exception& w) {
          std::cerr << "\nfastfrenet evaluate: " << w.what() << "\n";
        }
        std::cerr << "\nfastfrenet evaluate: " << tasks[t].file << " problem " << tasks[t].id << ": " << e.what() << "\n";
      }
      const std::size_t n = ++done;
      std::fprintf(stderr, "\r[%-40s] %zu/%zu", std::string(40 * n / tasks.size(), '#').c_str(), n, tasks.size());
    }
  });
  std::fprintf(stderr, "\n");
  std::signal(SIGINT, SIG_DFL), std::signal(SIGTERM, SIG_DFL);
  const bool interrupted = g_interrupted.exchange(false);
  for (std::size_t t = 0; t < tasks.size(); ++t)
    if (status[t].empty()) {  // never started: named, so the summary says exactly what is left
      status[t] = "not_run";
      json[t] = "{\"file\": " + json_string(fs::path(tasks[t].file).filename().string()) + ", \"problem\": " +
                std::to_string(tasks[t].id) + ", \"status\": \"not_run\", \"message\": \"evaluate was interrupted " +
                "before this task started\", \"scenario_side\": false}";
    }
  if (interrupted) std::fprintf(stderr, "fastfrenet evaluate: interrupted; the summary covers the finished tasks\n");
  std::map<std::string, std::size_t> by_status;
  std::size_t successes = 0, unreachable = 0;
  for (std::size_t t = 0; t < status.size(); ++t)
    ++by_status[status[t]], successes += status[t].rfind("goal_reached", 0) == 0, unreachable += scenario_side[t];
  const std::size_t reachable = tasks.size() - unreachable;
  const double rate_reachable = reachable ? static_cast<double>(successes) / static_cast<double>(reachable) : 0.0;
  std::ostringstream o;
  o.precision(15);  // full metres-and-millimetres at UTM coordinates (6 digits lose 10 m)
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
    << ", \"unreachable\": " << unreachable << ", \"success_rate_reachable\": " << rate_reachable
    << ", \"interrupted\": " << (interrupted ? "true" : "false") << ", \"results\": [\n";
  for (std::size_t t = 0; t < json.size(); ++t) o << "  " << json[t] << (t + 1 < json.size() ? ",\n" : "\n");
  o << "]}\n";
  write_file(fs::path(out_dir) / "summary.json", o.str());
  EvaluationCounts counts;  // the paper's success-rate figure: problems per status
  counts.problems.insert(by_status.begin(), by_status.end());
  counts.total = tasks.size(), counts.successes = successes, counts.reachable = reachable;
  write_summary_picture(out_dir, counts);
  std::printf("| status | count | share |\n|---|---|---|\n");
  for (const auto& [k, v] : by_status)
    std::printf("| %s | %zu | %.1f %% |\n", k.c_str(), v, 100.0 * static_cast<double>(v) / static_cast<double>(tasks.size()));
  if (tasks.empty()) {
    std::printf("no planning problem could be evaluated (%zu file(s) unreadable: summary.json lists them)\n", files.size());
    return 0;
  }
  std::printf("success (goal region reached): %zu of %zu = %.1f %%\n", successes, tasks.size(),
              100.0 * static_cast<double>(successes) / static_cast<double>(tasks.size()));
  std::printf("of the %zu whose goal is reachable (%zu end for a scenario-side reason): %.1f %%\n", reachable,
              unreachable, 100.0 * rate_reachable);
  return interrupted ? 130 : 0;
}

}  // namespace fastfrenet::app
