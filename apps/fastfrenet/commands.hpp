#pragma once
// The fastfrenet subcommands (main.cpp parses the command line with CLI11 and calls one of them).

#include <string>
#include <vector>

#include "fastfrenet/scenario/scenario.hpp"
#include "fastfrenet/simulation/closed_loop.hpp"

namespace fastfrenet::app {

/// JSON summary of a CommonRoad scenario.
int info(const std::string& path);

/// Closed-loop planning of every planning problem of a scenario: one JSON line per problem. With `render_dir`, one
/// PNG per planning cycle (every `png_every`-th; 0: none) in render_dir/SCENARIO-PROBLEM/ and an animated GIF
/// render_dir/SCENARIO-PROBLEM.gif. With `overview`, a picture of each whole run there (viz::scene_overview); with
/// `profile`, the stages' time per cycle stacked (a second planning problem's pictures go to STEM-ID.png beside).
int plan(const std::string& path, const planner::PlannerConfig& cfg, const std::string& render_dir, int png_every,
         const std::string& overview = {}, const std::string& profile = {});

/// The closed loop over many scenarios in parallel: out_dir/summary.json, one JSON per problem, a solution file per
/// problem that reached its goal, and the status table on stdout.
int evaluate(const std::vector<std::string>& inputs, int jobs, const std::string& out_dir,
             const planner::PlannerConfig& cfg);

/// The multi-agent simulation of one scenario: its planning problems (with_ego) and the recorded vehicles named in
/// `obstacles` (empty: every one that can be an agent) as agents, `jobs` threads; a JSON line per agent and one of
/// totals. With `render_dir`, an animated GIF of the run: render_dir/SCENARIO-agents.gif.
int agents(const std::string& path, const std::vector<planner::ElementId>& obstacles, bool with_ego, int jobs,
           const planner::PlannerConfig& cfg, const std::string& render_dir);

/// A name from an input file (a scenario's benchmark id) made safe for a file name inside an output folder: every
/// character but letters, digits and . _ + - becomes '_', leading dots go ("../../x" -> "_.._x"; "" -> "scenario").
inline std::string safe_file_name(const std::string& name) {
  std::string out;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '_' || c == '+' || c == '-';
    out += ok ? c : '_';
  }
  while (!out.empty() && out.front() == '.') out.erase(out.begin());
  return out.empty() ? std::string("scenario") : out;
}

/// One JSON object of a planning problem's result (status, steps, per-stage cycle times).
std::string result_json(const planner::Scenario& s, const std::string& file, const planner::PlanningProblem& problem,
                        const planner::SimulationResult& r);

}  // namespace fastfrenet::app
