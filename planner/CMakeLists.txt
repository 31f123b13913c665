add_library(fastfrenet_planner src/commonroad_reader.cpp src/obstacle.cpp src/curvilinear_frame.cpp src/goal.cpp src/routing.cpp src/solution.cpp src/reference_path.cpp src/reference_workload.cpp
  src/sampling.cpp src/spline_fit.cpp src/vehicle.cpp src/geometry.cpp src/collision.cpp src/road_boundary.cpp
  src/prediction.cpp src/funnel.cpp src/closed_loop.cpp src/closed_loop_agent.cpp src/multi_agent.cpp src/occlusion.cpp src/weight_adaptation.cpp src/route_keeper.cpp src/config.cpp src/behavior.cpp)
add_library(fastfrenet::planner ALIAS fastfrenet_planner)
set_target_properties(fastfrenet_planner PROPERTIES EXPORT_NAME planner OUTPUT_NAME fastfrenet_planner)
target_include_directories(fastfrenet_planner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(fastfrenet_planner PUBLIC fastfrenet::kernels PRIVATE pugixml::pugixml yaml-cpp $<BUILD_INTERFACE:fastfrenet_flags>)
install(TARGETS fastfrenet_planner EXPORT fastfrenetTargets)
install(DIRECTORY include/ DESTINATION include)
