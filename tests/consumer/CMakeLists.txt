# Two tiny downstream projects: each finds an installed FastFrenet with find_package and links its targets.
cmake_minimum_required(VERSION 3.25)
project(fastfrenet_consumer LANGUAGES CXX)
find_package(fastfrenet 0.1 REQUIRED)
# The whole planner through the umbrella target.
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE fastfrenet::planner fastfrenet::kernels)
# Only the kernel and the lowest layers: its link line must name no CommonRoad, YAML or picture library
# (run_consumer.cmake checks it).
add_executable(consumer_frame frame_main.cpp)
target_link_libraries(consumer_frame PRIVATE fastfrenet::kernels fastfrenet::frame fastfrenet::motion)
