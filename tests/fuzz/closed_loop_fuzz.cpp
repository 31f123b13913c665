// libFuzzer target for a short closed loop on fuzzed CommonRoad scenarios: a file that reads is planned for a few
// steps (level 0, at most 4 steps per planning problem, the first two problems) and ends with some status and a
// message, or the reader or planner throws InvalidInput; nothing else may happen (no crash, no other exception, no
// sanitizer report, no status without a message). Built by scripts/fuzz (FASTFRENET_FUZZ, clang).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/scenario/scenario.hpp"
#include "fastfrenet/simulation/closed_loop.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace planner = fastfrenet::planner;
  planner::Scenario s;
  try {
    s = planner::read_commonroad(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const fastfrenet::InvalidInput&) {
    return 0;
  }
  // Road networks wider than kMaxSpan are read (the reader fuzzer covers them) but not planned here: the closed
  // loop's set-up (route, reference fit, road fit) is linear in the route's length, measured 4.6 s in a release
  // build for a 318 km route through a mutated lanelet bound, over 90 s with the sanitizers, past libFuzzer's 20 s
  // timeout. The shared scenarios span at most 2.5 km.
  constexpr double kMaxSpan = 20000.0;  // m
  double lo_x = INFINITY, hi_x = -INFINITY, lo_y = INFINITY, hi_y = -INFINITY;
  for (const planner::Lanelet& l : s.lanelets)
    for (const auto* bound : {&l.left, &l.right})
      for (const planner::Point2& p : *bound)
        lo_x = std::min(lo_x, p.x), hi_x = std::max(hi_x, p.x), lo_y = std::min(lo_y, p.y), hi_y = std::max(hi_y, p.y);
  if (hi_x - lo_x > kMaxSpan || hi_y - lo_y > kMaxSpan) return 0;
  static const planner::PlannerConfig cfg = [] {
    auto c = planner::PlannerConfig::defaults();
    c.level = 0, c.fallback_level = -1, c.max_steps = 4;
    return c;
  }();
  for (std::size_t i = 0; i < s.planning_problems.size() && i < 2; ++i) {
    try {
      const planner::SimulationResult r = planner::simulate(s, s.planning_problems[i], cfg);
      if (r.status != planner::AgentStatus::goal_reached && r.message.empty()) {
        std::fprintf(stderr, "closed_loop_fuzz: status %s without a message\n",
                     std::string(planner::status_name(r.status)).c_str());
        std::abort();
      }
    } catch (const fastfrenet::InvalidInput&) {
    }
  }
  return 0;
}
