# libFuzzer targets (FASTFRENET_FUZZ=ON with clang; scripts/fuzz builds and runs them): the CommonRoad reader, the
# YAML configuration and a short closed loop. Every library is compiled with -fsanitize=fuzzer-no-link (coverage)
# and ASan + UBSan through fastfrenet_flags; only these executables link libFuzzer's main.
foreach(target commonroad_reader config closed_loop)
  add_executable(fastfrenet-fuzz-${target} ${target}_fuzz.cpp)
  target_link_libraries(fastfrenet-fuzz-${target} PRIVATE fastfrenet::planner fastfrenet_flags)
  target_link_options(fastfrenet-fuzz-${target} PRIVATE -fsanitize=fuzzer)
endforeach()
