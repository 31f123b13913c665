// fastfrenet: the command-line front end (CLI11).
//   fastfrenet info SCENARIO.xml                  JSON summary of a CommonRoad scenario
//   fastfrenet plan SCENARIO.xml [--config FILE] [--render DIR [--png-every N]]
//                                                 closed-loop planning of every planning problem, one JSON line each
//   fastfrenet evaluate FILES_OR_DIRS... [--jobs N] [--out DIR] [--config FILE]
//                                                 the closed loop over many scenarios in parallel
//   fastfrenet bench [ARGS...]                    the reference workload table (runs fastfrenet-bench beside it)

#include <CLI/CLI.hpp>
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/planner/config.hpp"

namespace ff = fastfrenet;

namespace {

/// `fastfrenet bench ARGS` is `fastfrenet-bench ARGS` from the same folder (one benchmark program, two names).
int bench(const char* self, std::vector<std::string> args) {
  std::error_code ec;
  auto dir = std::filesystem::canonical("/proc/self/exe", ec).parent_path();
  if (ec) dir = std::filesystem::path(self).parent_path();
  const std::string program = (dir / "fastfrenet-bench").string();
  std::vector<char*> argv{const_cast<char*>(program.c_str())};
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  execv(program.c_str(), argv.data());
  std::cerr << "fastfrenet bench: cannot run " << program << "\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"FastFrenet: sampling-based Frenet motion planning on CommonRoad scenarios"};
  app.require_subcommand(1);
  std::string scenario, config, render, out = "evaluation";
  std::vector<std::string> inputs, bench_args;
  int jobs = 0, png_every = 1;

  auto* info = app.add_subcommand("info", "JSON summary of a CommonRoad scenario");
  info->add_option("scenario", scenario, "CommonRoad XML file")->required();

  auto* plan = app.add_subcommand("plan", "closed-loop planning of every planning problem of a scenario");
  plan->add_option("scenario", scenario, "CommonRoad XML file")->required();
  plan->add_option("--config", config, "planner configuration (YAML, docs/configuration.md)");
  plan->add_option("--render", render, "write a PNG per cycle and an animated GIF of each run into this folder");
  plan->add_option("--png-every", png_every, "with --render: a PNG every N cycles (0: GIF only)")->check(CLI::NonNegativeNumber);

  auto* evaluate = app.add_subcommand("evaluate", "the closed loop over many scenarios in parallel");
  evaluate->add_option("inputs", inputs, "CommonRoad XML files or folders of them")->required();
  evaluate->add_option("--jobs", jobs, "threads (0: all cores)")->check(CLI::NonNegativeNumber);
  evaluate->add_option("--out", out, "folder for summary.json, per-problem results and solutions");
  evaluate->add_option("--config", config, "planner configuration (YAML, docs/configuration.md)");

  auto* bench_cmd = app.add_subcommand("bench", "the reference workload table (fastfrenet-bench; --help lists its options)");
  bench_cmd->prefix_command();  // everything after 'bench' goes to fastfrenet-bench
  bench_cmd->set_help_flag();

  CLI11_PARSE(app, argc, argv);
  try {
    if (*bench_cmd) return bench(argv[0], bench_cmd->remaining());
    const auto cfg = config.empty() ? ff::planner::PlannerConfig::defaults() : ff::planner::load_planner_config_file(config);
    if (*info) return ff::app::info(scenario);
    if (*plan) return ff::app::plan(scenario, cfg, render, png_every);
    return ff::app::evaluate(inputs, jobs, out, cfg);
  } catch (const ff::InvalidInput& e) {
    std::cerr << "fastfrenet: " << e.what() << "\n";
    return 1;
  }
}
