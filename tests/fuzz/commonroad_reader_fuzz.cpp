// libFuzzer target for the CommonRoad reader and what consumes its result directly: any input either reads or
// throws InvalidInput, and a scenario that reads can be asked for obstacle states and regions, traffic-light
// colours and routes; nothing else may happen (no crash, no other exception, no sanitizer report). Built by
// scripts/fuzz with clang.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/scenario/routing.hpp"
#include "fastfrenet/scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fastfrenet::planner::Scenario s;
  try {
    s = fastfrenet::planner::read_commonroad(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const fastfrenet::InvalidInput&) {
    return 0;
  }
  for (const auto& o : s.obstacles)
    for (int k : {o.first_step(), o.first_step() + 1, o.last_step().value_or(0)}) {
      (void)o.state_at(k);
      (void)o.occupancy_at(k);
    }
  for (const auto& tl : s.traffic_lights) (void)tl.color_at(7);
  for (const auto& p : s.planning_problems) (void)fastfrenet::planner::candidate_routes(s, p, 2);
  return 0;
}
