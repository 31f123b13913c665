add_executable(fastfrenet-bench fastfrenet_bench.cpp)
target_link_libraries(fastfrenet-bench PRIVATE fastfrenet::planner fastfrenet_flags)
install(TARGETS fastfrenet-bench)

find_package(CLI11 REQUIRED)
add_executable(fastfrenet fastfrenet/main.cpp fastfrenet/info.cpp fastfrenet/plan.cpp fastfrenet/evaluate.cpp)
target_link_libraries(fastfrenet PRIVATE fastfrenet::planner fastfrenet::viz CLI11::CLI11 fastfrenet_flags)
install(TARGETS fastfrenet)
