// Google Benchmark timings of the CommonRoad side (issue 4's targets): reading a ~2.5 MB scenario (<= 30 ms) and
// routing on a 100-lanelet map (<= 1 ms). The synthetic inputs are generated here, so the timings run without
// ../shared; the largest shared file (DEU_Reutlingen-5_1_T-1, 2.7 MB) is timed when it is there.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "fastfrenet/scenario/routing.hpp"
#include "fastfrenet/scenario/scenario.hpp"

namespace ff = fastfrenet;

namespace {

std::string point(double x, double y) {
  std::ostringstream o;
  o << "<point><x>" << x << "</x><y>" << y << "</y></point>";
  return o.str();
}

/// A 2020a scenario: `lanes` parallel lanes of `segments` 20 m lanelets (successors along each lane, same-direction
/// neighbours across), `obstacles` dynamic obstacles with `steps` trajectory states, one planning problem whose
/// goal is the last lanelet of the leftmost lane.
std::string synthetic_scenario(int lanes, int segments, int points_per_bound, int obstacles, int steps) {
  std::ostringstream o;
  o << R"(<?xml version="1.0" encoding="UTF-8"?>)" << "\n"
    << R"(<commonRoad commonRoadVersion="2020a" benchmarkID="ZAM_Synthetic-1_1_T-1" timeStepSize="0.1">)" << "\n";
  auto id = [&](int lane, int seg) { return 1 + lane * segments + seg; };
  for (int lane = 0; lane < lanes; ++lane)
    for (int seg = 0; seg < segments; ++seg) {
      o << "<lanelet id=\"" << id(lane, seg) << "\">";
      for (const char* side : {"leftBound", "rightBound"}) {
        const double y = 3.5 * lane + (side[0] == 'l' ? 3.5 : 0.0);
        o << "<" << side << ">";
        for (int k = 0; k < points_per_bound; ++k) o << point(20.0 * seg + 20.0 * k / (points_per_bound - 1), y);
        o << "</" << side << ">";
      }
      if (seg > 0) o << "<predecessor ref=\"" << id(lane, seg - 1) << "\"/>";
      if (seg + 1 < segments) o << "<successor ref=\"" << id(lane, seg + 1) << "\"/>";
      if (lane + 1 < lanes) o << "<adjacentLeft ref=\"" << id(lane + 1, seg) << "\" drivingDir=\"same\"/>";
      if (lane > 0) o << "<adjacentRight ref=\"" << id(lane - 1, seg) << "\" drivingDir=\"same\"/>";
      o << "</lanelet>\n";
    }
  const int first_obstacle = 1 + lanes * segments + 10;
  for (int i = 0; i < obstacles; ++i) {
    const double y = 1.75 + 3.5 * (i % lanes);
    auto state = [&](const char* tag, int k) {
      o << "<" << tag << "><position>" << point(5.0 * i + 1.5 * k, y) << "</position>"
        << "<orientation><exact>0</exact></orientation><time><exact>" << k << "</exact></time>"
        << "<velocity><exact>15</exact></velocity></" << tag << ">";
    };
    o << "<dynamicObstacle id=\"" << first_obstacle + i << "\"><type>car</type>"
      << "<shape><rectangle><length>4.5</length><width>1.8</width></rectangle></shape>";
    state("initialState", 0);
    o << "<trajectory>";
    for (int k = 1; k <= steps; ++k) state("state", k);
    o << "</trajectory></dynamicObstacle>\n";
  }
  o << "<planningProblem id=\"" << first_obstacle + obstacles << "\"><initialState><position>" << point(2.0, 1.75)
    << "</position><orientation><exact>0</exact></orientation><time><exact>0</exact></time>"
    << "<velocity><exact>10</exact></velocity><yawRate><exact>0</exact></yawRate><slipAngle><exact>0</exact>"
    << "</slipAngle></initialState><goalState><position><lanelet ref=\"" << id(lanes - 1, segments - 1)
    << "\"/></position><time><intervalStart>0</intervalStart><intervalEnd>100</intervalEnd></time></goalState>"
    << "</planningProblem>\n</commonRoad>\n";
  return o.str();
}

void BM_ReadSyntheticScenario(benchmark::State& state) {
  // 100 lanelets with 30-point bounds and 100 obstacles with 100 states: about the size of the largest shared file.
  const std::string xml = synthetic_scenario(4, 25, 30, 100, 100);
  for (auto _ : state) benchmark::DoNotOptimize(ff::planner::read_commonroad(xml));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * xml.size()));
  state.counters["MB"] = static_cast<double>(xml.size()) / 1e6;
}

std::string largest_shared_file() {
  const std::filesystem::path p = std::filesystem::path(FASTFRENET_SHARED_SCENARIOS) / "DEU_Reutlingen-5_1_T-1.xml";
  if (!std::filesystem::exists(p)) return {};
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void BM_ReadLargestSharedScenario(benchmark::State& state) {
  const std::string xml = largest_shared_file();
  if (xml.empty()) return state.SkipWithError("DEU_Reutlingen-5_1_T-1.xml not found under FASTFRENET_SHARED_SCENARIOS");
  for (auto _ : state) benchmark::DoNotOptimize(ff::planner::read_commonroad(xml));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * xml.size()));
  state.counters["MB"] = static_cast<double>(xml.size()) / 1e6;
}

const ff::planner::Scenario& map100() {
  static const ff::planner::Scenario s = ff::planner::read_commonroad(synthetic_scenario(4, 25, 10, 0, 0));
  return s;
}

void BM_ShortestRoute100Lanelets(benchmark::State& state) {
  const auto& s = map100();
  const std::vector<ff::planner::ElementId> goal{s.lanelets.back().id};  // far corner: lane changes and 500 m
  for (auto _ : state) benchmark::DoNotOptimize(ff::planner::shortest_route(s, s.lanelets.front().id, goal));
}

void BM_PlanRoute100Lanelets(benchmark::State& state) {
  // The planning problem's route: start lanelet under the initial state, goal lanelets, Dijkstra, centre line.
  const auto& s = map100();
  for (auto _ : state) benchmark::DoNotOptimize(ff::planner::plan_route(s, s.planning_problems[0]));
}

void BM_CandidateRoutes100Lanelets(benchmark::State& state) {
  const auto& s = map100();
  const auto k = static_cast<std::size_t>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(ff::planner::candidate_routes(s, s.planning_problems[0], k));
}

}  // namespace

BENCHMARK(BM_ReadSyntheticScenario)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadLargestSharedScenario)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ShortestRoute100Lanelets)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PlanRoute100Lanelets)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CandidateRoutes100Lanelets)->Arg(3)->Arg(10)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
