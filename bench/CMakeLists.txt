# Google Benchmark timings (timings-*.cpp, one executable each); the paper-style table is apps/fastfrenet-bench.
add_executable(fastfrenet-timings-kernel timings-kernel.cpp)
target_link_libraries(fastfrenet-timings-kernel PRIVATE fastfrenet::planner benchmark::benchmark fastfrenet_flags)
add_executable(fastfrenet-timings-frame timings-frame.cpp)
target_link_libraries(fastfrenet-timings-frame PRIVATE fastfrenet::planner benchmark::benchmark fastfrenet_flags)
add_executable(fastfrenet-timings-scenario timings-scenario.cpp)
target_link_libraries(fastfrenet-timings-scenario PRIVATE fastfrenet::planner benchmark::benchmark fastfrenet_flags)
target_compile_definitions(fastfrenet-timings-scenario PRIVATE
  FASTFRENET_SHARED_SCENARIOS="${FASTFRENET_SHARED_SCENARIOS}")
add_executable(fastfrenet-timings-closed-loop timings-closed-loop.cpp)
target_link_libraries(fastfrenet-timings-closed-loop PRIVATE fastfrenet::planner benchmark::benchmark fastfrenet_flags)
target_compile_definitions(fastfrenet-timings-closed-loop PRIVATE FASTFRENET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FASTFRENET_SHARED_SCENARIOS="${FASTFRENET_SHARED_SCENARIOS}")
add_executable(fastfrenet-timings-obstacles timings-obstacles.cpp)
target_link_libraries(fastfrenet-timings-obstacles PRIVATE fastfrenet::planner benchmark::benchmark fastfrenet_flags)
