// libFuzzer target for the CommonRoad reader: any input either reads or throws InvalidInput; nothing else may
// happen (no crash, no other exception, no sanitizer report). Built by scripts/fuzz with clang.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/planner/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto s = fastfrenet::planner::read_commonroad(std::string_view(reinterpret_cast<const char*>(data), size));
    (void)s;
  } catch (const fastfrenet::InvalidInput&) {
  }
  return 0;
}
