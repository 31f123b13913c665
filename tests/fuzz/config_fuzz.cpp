// libFuzzer target for the YAML configuration: any document either loads or throws InvalidInput (no crash, no
// other exception, no sanitizer report), and one that loads is written back (planner_config_to_yaml) to a document
// that loads to the same values, key by key. Built by scripts/fuzz (FASTFRENET_FUZZ, clang).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/simulation/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace planner = fastfrenet::planner;
  planner::PlannerConfig c;
  try {
    c = planner::load_planner_config(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const fastfrenet::InvalidInput&) {
    return 0;
  }
  const std::string yaml = planner::planner_config_to_yaml(c);
  try {
    if (planner::planner_config_values(planner::load_planner_config(yaml)) != planner::planner_config_values(c)) {
      std::fprintf(stderr, "config_fuzz: the written document reads back to other values:\n%s\n", yaml.c_str());
      std::abort();
    }
  } catch (const fastfrenet::InvalidInput& e) {
    std::fprintf(stderr, "config_fuzz: the written document does not load (%s):\n%s\n", e.what(), yaml.c_str());
    std::abort();
  }
  return 0;
}
