// Google Benchmark timings of whole closed-loop runs: the single-agent loop on the project's overtaking scenario
// (with and without occlusion-aware planning) and the multi-agent simulation on one and all threads; with
// ../shared also a recorded highway scene with 27 agents. Counter `per_cycle`: seconds per planning cycle (per
// agent cycle for the multi-agent runs).

#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <string>

#include "fastfrenet/simulation/closed_loop.hpp"
#include "fastfrenet/simulation/multi_agent.hpp"

namespace ff = fastfrenet;

namespace {

const ff::planner::Scenario& scenario(const std::string& path) {
  static std::map<std::string, ff::planner::Scenario> cache;
  auto it = cache.find(path);
  if (it == cache.end()) it = cache.emplace(path, ff::planner::read_commonroad_file(path)).first;
  return it->second;
}

const std::string kOwn = FASTFRENET_SOURCE_DIR "/data/scenarios/ZAM_OvertakingOncoming-1_1_T-1.xml";
const std::string kShared = FASTFRENET_SHARED_SCENARIOS "/USA_US101-15_1_T-1.xml";

void per_cycle(benchmark::State& state, std::size_t cycles) {
  state.counters["per_cycle"] =
      benchmark::Counter(static_cast<double>(cycles), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_ClosedLoop(benchmark::State& state) {
  const auto& s = scenario(kOwn);
  auto cfg = ff::planner::PlannerConfig::defaults();
  cfg.occlusion.enabled = state.range(0) != 0;
  std::size_t cycles = 0;
  for (auto _ : state) {
    const auto r = ff::planner::simulate(s, s.planning_problems.front(), cfg);
    cycles = r.cycles.size();
    benchmark::DoNotOptimize(r.final_step);
  }
  per_cycle(state, cycles);
}
BENCHMARK(BM_ClosedLoop)->ArgName("occlusion")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MultiAgent(benchmark::State& state, const std::string& path) {
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("missing " + path).c_str());
    return;
  }
  const auto& s = scenario(path);
  const auto agents = ff::planner::scenario_agents(s, ff::planner::PlannerConfig::defaults(), true);
  std::size_t cycles = 0;
  for (auto _ : state) {
    const auto r = ff::planner::simulate_agents(s, agents, static_cast<int>(state.range(0)));
    cycles = r.cycles;
    benchmark::DoNotOptimize(r.last_step);
  }
  state.counters["agents"] = static_cast<double>(agents.size());
  per_cycle(state, cycles);
}
BENCHMARK_CAPTURE(BM_MultiAgent, own, kOwn)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_MultiAgent, us101_15_1, kShared)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
