#pragma once
// The shared CommonRoad scenarios (../shared/scenarios, outside the repository) for the sweep tests.

#include <filesystem>
#include <string>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/planner/scenario.hpp"

namespace fastfrenet::test {

inline bool have_shared_scenarios() { return std::filesystem::exists(FASTFRENET_SHARED_SCENARIOS); }

/// Calls f(file name, scenario) for every shared scenario file the reader accepts and returns how many it
/// rejected (the 2017a file; tests/planner/commonroad_index_check.py checks each rejection and its reason).
template <class F>
std::size_t for_each_shared_scenario(F&& f) {
  std::size_t rejected = 0;
  for (const auto& entry : std::filesystem::directory_iterator(FASTFRENET_SHARED_SCENARIOS)) {
    if (entry.path().extension() != ".xml") continue;
    planner::Scenario s;
    try {
      s = planner::read_commonroad_file(entry.path().string());
    } catch (const InvalidInput&) {
      ++rejected;
      continue;
    }
    f(entry.path().filename().string(), s);
  }
  return rejected;
}

}  // namespace fastfrenet::test
