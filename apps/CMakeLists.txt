add_executable(fastfrenet-bench fastfrenet_bench.cpp)
target_link_libraries(fastfrenet-bench PRIVATE fastfrenet::planner fastfrenet_flags)
install(TARGETS fastfrenet-bench)
