include(GoogleTest)

add_executable(fastfrenet_tests
  kernels/polynomial_test.cpp
  kernels/frenet_to_cartesian_test.cpp
  kernels/feasibility_test.cpp
  kernels/backend_equivalence_test.cpp
  kernels/ordering_test.cpp
  kernels/validation_test.cpp
  planner/reference_path_test.cpp
  planner/sampling_test.cpp)
target_include_directories(fastfrenet_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fastfrenet_tests PRIVATE fastfrenet::planner GTest::gtest_main fastfrenet_flags)
gtest_discover_tests(fastfrenet_tests DISCOVERY_TIMEOUT 60)

# find_package(fastfrenet) from a separate project against a fresh install of this build.
add_test(NAME consumer_find_package
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(consumer_find_package PROPERTIES TIMEOUT 600)
