add_library(fastfrenet_soa src/trajectory_batch.cpp)
add_library(fastfrenet::soa ALIAS fastfrenet_soa)
set_target_properties(fastfrenet_soa PROPERTIES EXPORT_NAME soa OUTPUT_NAME fastfrenet_soa)
target_include_directories(fastfrenet_soa PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_compile_features(fastfrenet_soa PUBLIC cxx_std_20)
target_link_libraries(fastfrenet_soa PRIVATE $<BUILD_INTERFACE:fastfrenet_flags>)
install(TARGETS fastfrenet_soa EXPORT fastfrenetTargets)
install(DIRECTORY include/ DESTINATION include)
