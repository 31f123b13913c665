// fastfrenet: the command-line front end (CLI11).
//   fastfrenet info SCENARIO.xml                  JSON summary of a CommonRoad scenario
//   fastfrenet plan SCENARIO.xml [--config FILE] [--render DIR [--png-every N]] [--overview PNG] [--profile PNG] [--gpu]
//                                                 closed-loop planning of every planning problem, one JSON line each
//   fastfrenet evaluate FILES_OR_DIRS... [--jobs N] [--out DIR] [--config FILE] [--gpu]
//                                                 the closed loop over many scenarios in parallel
//   fastfrenet summary DIR                        an evaluation folder's table and summary.png, from its summary.json
//   fastfrenet agents SCENARIO.xml [--obstacles ID...] [--no-ego] [--jobs N] [--config FILE] [--render DIR]
//                                                 multi-agent simulation: recorded vehicles replaced by planning agents
//   fastfrenet bench [ARGS...]                    the reference workload table (runs fastfrenet-bench beside it)

#include <CLI/CLI.hpp>
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "summary.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/simulation/config.hpp"
#if defined(FASTFRENET_HAVE_CUDA)
#include "fastfrenet/kernels/cuda/evaluator.hpp"
#endif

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

/// --gpu: the kernel, the obstacle stage and the collision screen of every cycle on the CUDA backend (one Evaluator
/// per thread: each has its own stream and buffers). Throws InvalidInput when there is no device or no CUDA build.
ff::planner::BatchStage gpu_stage() {
#if defined(FASTFRENET_HAVE_CUDA)
  namespace cuda = ff::kernels::cuda;
  if (!cuda::available()) throw ff::InvalidInput("--gpu: " + cuda::device_description());
  return [](ff::soa::TrajectoryBatch& batch, const ff::kernels::ReferencePathView& path,
            const ff::kernels::EvaluationSettings& settings, const ff::kernels::ObstacleSteps& obstacles,
            const ff::kernels::ObstacleCostSettings& os, const ff::kernels::CollisionScreenDisks& screen,
            std::vector<ff::kernels::ScreenVerdict>& verdicts) {
    thread_local cuda::Evaluator gpu;
    gpu.evaluate(batch, path, settings, 1, true, &obstacles, os, &screen, &verdicts);
  };
#else
  throw ff::InvalidInput("--gpu: this build has no CUDA backend (the CUDA toolkit was not found at configure time)");
#endif
}

}  // namespace

/// An integer option in [lo, hi]: "abc" and -1 get a message that says so (CLI11's NonNegativeNumber printed a
/// 309-digit range for both).
CLI::Validator integer_in(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        std::size_t used = 0;
        long long v = 0;
        try {
          v = std::stoll(s, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != s.size() || s.empty()) return "must be an integer, got '" + s + "'";
        if (v < lo || v > hi) return "must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + s;
        return {};
      },
      "INT in " + std::to_string(lo) + ".." + std::to_string(hi));
}

int main(int argc, char** argv) {
  CLI::App app{"FastFrenet: sampling-based Frenet motion planning on CommonRoad scenarios"};
  app.require_subcommand(1);
  std::string scenario, config, render, overview, profile, out = "evaluation";
  std::vector<std::string> inputs, bench_args;
  int jobs = 0, png_every = 1;
  bool gpu = false;

  auto* info = app.add_subcommand("info", "JSON summary of a CommonRoad scenario");
  info->add_option("scenario", scenario, "CommonRoad XML file")->required();

  auto* plan = app.add_subcommand("plan", "closed-loop planning of every planning problem of a scenario");
  plan->add_option("scenario", scenario, "CommonRoad XML file")->required();
  plan->add_option("--config", config, "planner configuration (YAML, docs/configuration.md)");
  plan->add_option("--render", render, "write a PNG per cycle and an animated GIF of each run into this folder");
  plan->add_option("--png-every", png_every, "with --render: a PNG every N cycles (0: GIF only)")->check(integer_in(0, 1000000));
  plan->add_option("--overview", overview, "write a PNG of each whole run: the network, goal, route, driven path by speed, end status");
  plan->add_option("--profile", profile, "write a PNG of each run's planning time per cycle, stages stacked");
  plan->add_flag("--gpu", gpu, "evaluate each cycle's trajectories on the CUDA backend");

  auto* evaluate = app.add_subcommand("evaluate", "the closed loop over many scenarios in parallel");
  evaluate->add_option("inputs", inputs, "CommonRoad XML files or folders of them")->required();
  evaluate->add_option("--jobs", jobs, "threads (0: all cores)")->check(integer_in(0, 4096));
  evaluate->add_option("--out", out, "folder for summary.json, per-problem results and solutions");
  evaluate->add_option("--config", config, "planner configuration (YAML, docs/configuration.md)");
  evaluate->add_flag("--gpu", gpu, "evaluate each cycle's trajectories on the CUDA backend");

  auto* summary = app.add_subcommand("summary", "an evaluation folder's status table and summary.png, read back from its "
                                                "summary.json (with CommonRoad's verdicts once check-solutions --merge added them)");
  summary->add_option("folder", out, "the --out folder of fastfrenet evaluate")->required();

  std::vector<ff::planner::ElementId> agent_ids;
  bool no_ego = false;
  auto* agents = app.add_subcommand("agents", "multi-agent simulation: the recorded vehicles drive as planning agents");
  agents->add_option("scenario", scenario, "CommonRoad XML file")->required();
  agents->add_option("--obstacles", agent_ids, "ids of the dynamic obstacles that become agents (default: every one that can)");
  agents->add_flag("--no-ego", no_ego, "leave the planning problems out (only recorded vehicles drive as agents)");
  agents->add_option("--jobs", jobs, "threads (0: all cores)")->check(integer_in(0, 4096));
  agents->add_option("--config", config, "planner configuration (YAML, docs/configuration.md)");
  agents->add_option("--render", render, "write an animated GIF of the run into this folder");

  auto* bench_cmd = app.add_subcommand("bench", "the reference workload table (fastfrenet-bench; --help lists its options)");
  bench_cmd->prefix_command();  // everything after 'bench' goes to fastfrenet-bench
  bench_cmd->set_help_flag();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help prints and exits 0; every bad command line exits 1 (as the other errors), not CLI11's own codes.
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 1;
  }
  try {
    if (*bench_cmd) return bench(argv[0], bench_cmd->remaining());
    if (*summary) return ff::app::summary(out);
    auto cfg = config.empty() ? ff::planner::PlannerConfig::defaults() : ff::planner::load_planner_config_file(config);
    if (gpu) cfg.batch_stage = gpu_stage();
    if (*info) return ff::app::info(scenario);
    if (*plan) return ff::app::plan(scenario, cfg, render, png_every, overview, profile);
    if (*agents) return ff::app::agents(scenario, agent_ids, !no_ego, jobs, cfg, render);
    return ff::app::evaluate(inputs, jobs, out, cfg);
  } catch (const ff::InvalidInput& e) {
    std::cerr << "fastfrenet: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {  // file system and the like: still a message, not a crash
    std::cerr << "fastfrenet: " << e.what() << "\n";
    return 1;
  }
}
