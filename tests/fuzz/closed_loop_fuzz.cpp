// libFuzzer target for a short closed loop on fuzzed CommonRoad scenarios: a file that reads is planned for a few
// steps (level 0, at most 4 steps per planning problem, the first two problems) and ends with some status and a
// message, or the reader or planner throws InvalidInput; nothing else may happen (no crash, no other exception, no
// sanitizer report, no status without a message). Built by scripts/fuzz (FASTFRENET_FUZZ, clang).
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
