add_executable(fastfrenet-bench fastfrenet_bench.cpp)
find_package(nlohmann_json 3.10 REQUIRED)  # reading summary.json and --peer-json (Debian nlohmann-json3-dev)
target_link_libraries(fastfrenet-bench PRIVATE fastfrenet::planner fastfrenet::viz nlohmann_json::nlohmann_json
  fastfrenet_flags)
if(FASTFRENET_HAVE_CUDA)
  target_sources(fastfrenet-bench PRIVATE bench_cuda.cpp)
  target_link_libraries(fastfrenet-bench PRIVATE fastfrenet::cuda)
endif()
install(TARGETS fastfrenet-bench)

find_package(CLI11 REQUIRED)
add_executable(fastfrenet fastfrenet/main.cpp fastfrenet/info.cpp fastfrenet/plan.cpp fastfrenet/evaluate.cpp
  fastfrenet/agents.cpp fastfrenet/summary.cpp)
target_link_libraries(fastfrenet PRIVATE fastfrenet::planner fastfrenet::viz CLI11::CLI11 nlohmann_json::nlohmann_json
  fastfrenet_flags)
if(FASTFRENET_HAVE_CUDA)
  target_link_libraries(fastfrenet PRIVATE fastfrenet::cuda)
endif()
install(TARGETS fastfrenet)
