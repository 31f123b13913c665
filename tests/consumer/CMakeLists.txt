# A tiny downstream project: finds an installed FastFrenet with find_package and links its targets.
cmake_minimum_required(VERSION 3.25)
project(fastfrenet_consumer LANGUAGES CXX)
find_package(fastfrenet 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE fastfrenet::planner fastfrenet::kernels)
