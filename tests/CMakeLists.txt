include(GoogleTest)

add_executable(fastfrenet_tests
  kernels/backend_equivalence_test.cpp kernels/cuda_block_emulation_test.cpp kernels/feasibility_test.cpp kernels/frenet_to_cartesian_test.cpp kernels/obstacle_costs_test.cpp kernels/ordering_test.cpp kernels/polynomial_test.cpp kernels/validation_test.cpp
  frame/curvilinear_frame_test.cpp frame/reference_path_test.cpp frame/spline_fit_test.cpp
  motion/sampling_test.cpp
  scenario/commonroad_reader_test.cpp scenario/goal_test.cpp scenario/obstacle_sweep_test.cpp scenario/obstacle_test.cpp scenario/routing_test.cpp scenario/solution_test.cpp
  funnel/best_first_test.cpp funnel/collision_test.cpp funnel/funnel_test.cpp funnel/prediction_test.cpp funnel/road_boundary_test.cpp
  behavior/behavior_test.cpp behavior/occlusion_test.cpp behavior/weight_adaptation_test.cpp
  simulation/closed_loop_test.cpp simulation/config_test.cpp simulation/goal_reaching_test.cpp simulation/goal_window_test.cpp simulation/multi_agent_test.cpp simulation/overtaking_test.cpp simulation/road_fit_test.cpp simulation/route_fit_sweep_test.cpp simulation/tracking_test.cpp simulation/far_coordinates_test.cpp
  viz/render_test.cpp viz/chart_test.cpp)
target_include_directories(fastfrenet_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/kernels/cuda/src)
target_compile_definitions(fastfrenet_tests PRIVATE FASTFRENET_SHARED_SCENARIOS="${FASTFRENET_SHARED_SCENARIOS}"
  FASTFRENET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(fastfrenet_tests PRIVATE fastfrenet::planner fastfrenet::viz pugixml::pugixml yaml-cpp GTest::gtest_main fastfrenet_flags)
gtest_discover_tests(fastfrenet_tests DISCOVERY_TIMEOUT 60)

# The narrow phase against FCL's GJK (independent truth for the separating-axis test), when FCL is installed.
find_package(fcl QUIET)
if(fcl_FOUND)
  add_executable(fastfrenet_fcl_tests frame/fcl_crosscheck_test.cpp)
  target_link_libraries(fastfrenet_fcl_tests PRIVATE fastfrenet::planner fcl GTest::gtest_main fastfrenet_flags)
  gtest_discover_tests(fastfrenet_fcl_tests DISCOVERY_TIMEOUT 60)
else()
  message(STATUS "FCL not found: the FCL cross-check of the collision narrow phase is not built")
endif()

# The CUDA backend against the scalar reference (skipped at run time without a GPU).
if(FASTFRENET_HAVE_CUDA)
  add_executable(fastfrenet_cuda_tests kernels/cuda_test.cpp)
  target_link_libraries(fastfrenet_cuda_tests PRIVATE fastfrenet::cuda fastfrenet::planner GTest::gtest_main fastfrenet_flags)
  target_include_directories(fastfrenet_cuda_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(fastfrenet_cuda_tests DISCOVERY_TIMEOUT 60)
endif()

# find_package(fastfrenet) from a separate project against a fresh install of this build.
add_test(NAME consumer_find_package
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(consumer_find_package PROPERTIES TIMEOUT 600)

# The benchmark runner works and writes the documented JSON (a smoke test, not a timing).
if(FASTFRENET_BUILD_BENCHMARKS)
  add_test(NAME bench_runner_json
    COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:fastfrenet-bench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/bench.json
      -DPEER_JSON=${PROJECT_SOURCE_DIR}/bench/peer-frenetix-0.4.0.json -P ${CMAKE_CURRENT_SOURCE_DIR}/bench_runner_json.cmake)
  # bench/ab-instructions counts the same per cycle for one build given twice (valgrind: not with sanitizers).
  find_program(FASTFRENET_VALGRIND valgrind)
  find_package(Python3 COMPONENTS Interpreter QUIET)
  if(FASTFRENET_VALGRIND AND Python3_Interpreter_FOUND AND NOT FASTFRENET_SANITIZE)
    add_test(NAME bench_ab_instructions
      COMMAND ${CMAKE_COMMAND} -DPYTHON=${Python3_EXECUTABLE} -DSCRIPT=${PROJECT_SOURCE_DIR}/bench/ab-instructions
        -DBENCH=$<TARGET_FILE:fastfrenet-bench> -P ${CMAKE_CURRENT_SOURCE_DIR}/bench_ab_instructions.cmake)
    set_tests_properties(bench_ab_instructions PROPERTIES TIMEOUT 300)
  endif()
endif()

# The closed loop through the command line on the project's own scenario files.
add_test(NAME cli_evaluate
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:fastfrenet> -DSCENARIOS=${PROJECT_SOURCE_DIR}/data/scenarios
    -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli-evaluate -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_evaluate.cmake)
# The command line's error paths: exit 1 and a message naming the problem.
add_test(NAME cli_errors
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:fastfrenet> -DSCENARIOS=${PROJECT_SOURCE_DIR}/data/scenarios
    -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli-errors -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_errors.cmake)
# One failing task does not cost the batch (issue: hardening).
add_test(NAME cli_evaluate_isolation
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:fastfrenet> -DSCENARIOS=${PROJECT_SOURCE_DIR}/data/scenarios
    -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli-isolation -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_evaluate_isolation.cmake)
# Results independent of the thread count (the overtaking scenarios take minutes in the sanitizer build: Release
# builds only).
if(NOT FASTFRENET_SANITIZE)
  add_test(NAME cli_evaluate_interrupt
    COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:fastfrenet> -DSCENARIOS=${PROJECT_SOURCE_DIR}/data/scenarios
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli-interrupt -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_evaluate_interrupt.cmake)
  add_test(NAME cli_plan_interrupt
    COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:fastfrenet> -DSCENARIOS=${PROJECT_SOURCE_DIR}/data/scenarios
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli-plan-interrupt -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_plan_interrupt.cmake)
  add_test(NAME cli_evaluate_deterministic
    COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:fastfrenet> -DSCENARIOS=${PROJECT_SOURCE_DIR}/data/scenarios
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli-deterministic -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_deterministic.cmake)
endif()

# Cross-check against the public Frenetix core: FASTFRENET_PEER_PYTHON names a Python with `frenetix==0.4.0`
# installed, by default the project's environment that scripts/setup makes (.venv); without one the test reports
# itself skipped.
add_executable(fastfrenet-peer-export peer/export_states.cpp)
target_link_libraries(fastfrenet-peer-export PRIVATE fastfrenet::planner fastfrenet_flags)
set(_env "${PROJECT_SOURCE_DIR}/.venv")
if(DEFINED ENV{FASTFRENET_VENV})
  set(_env "$ENV{FASTFRENET_VENV}")
endif()
set(FASTFRENET_PYTHON_ENV "${_env}" CACHE PATH "The project's Python environment (scripts/setup)")
set(_peer_python python3)
if(EXISTS "${FASTFRENET_PYTHON_ENV}/bin/python")
  set(_peer_python "${FASTFRENET_PYTHON_ENV}/bin/python")
endif()
set(FASTFRENET_PEER_PYTHON "${_peer_python}" CACHE STRING "Python interpreter with frenetix==0.4.0 for the peer cross-check")
add_test(NAME peer_frenetix_crosscheck
  COMMAND ${FASTFRENET_PEER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/peer/frenetix_crosscheck.py
          $<TARGET_FILE:fastfrenet-peer-export> 2)
set_tests_properties(peer_frenetix_crosscheck PROPERTIES SKIP_RETURN_CODE 77)

# Every shared CommonRoad scenario read and checked against independent statistics (skipped without them).
add_test(NAME commonroad_shared_scenarios
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/scenario/commonroad_index_check.py $<TARGET_FILE:fastfrenet>
          ${FASTFRENET_SHARED_SCENARIOS})
set_tests_properties(commonroad_shared_scenarios PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)

# The layers' includes point one way (scripts/check-layers), and the check names an upward include when one is there.
add_test(NAME layers_point_one_way COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check-layers)
add_test(NAME layers_check_names_an_upward_include
  COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check-layers
          --pretend planner/frame/src/geometry.cpp=fastfrenet/simulation/closed_loop.hpp)
set_tests_properties(layers_check_names_an_upward_include PROPERTIES PASS_REGULAR_EXPRESSION
  "planner/frame/src/geometry.cpp:[0-9]+: frame must not include fastfrenet/simulation/closed_loop.hpp")

# CommonRoad's own checker (commonroad-drivability-checker's valid_solution, in the environment scripts/setup makes)
# judges the closed loop's solution files: the project's scenarios must all be solved validly; on every second
# shared scenario every file must be readable and KS-feasible, every goal_reached run valid (but for CommonRoad's
# own collision and boundary geometry), and the valid rate of the reachable problems must hold its measured level
# (72 % on the whole set, docs/evaluation.md; the floor leaves room for ISA-dependent float results). Release
# builds only (minutes in the sanitizer build).
if(NOT FASTFRENET_SANITIZE)
  add_test(NAME official_check_own_scenarios
    COMMAND ${FASTFRENET_PEER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/simulation/official_check.py $<TARGET_FILE:fastfrenet>
            ${PROJECT_SOURCE_DIR}/data/scenarios ${CMAKE_CURRENT_BINARY_DIR}/official-own --all-valid)
  add_test(NAME official_check_shared_scenarios
    COMMAND ${FASTFRENET_PEER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/simulation/official_check.py $<TARGET_FILE:fastfrenet>
            ${FASTFRENET_SHARED_SCENARIOS} ${CMAKE_CURRENT_BINARY_DIR}/official-shared --every 2 --min-valid-rate 0.62)
  set_tests_properties(official_check_own_scenarios official_check_shared_scenarios PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 600 FAIL_REGULAR_EXPRESSION "FAIL ")
endif()

# The README's C++ snippets compiled and run as written (tests/readme/snippets.cmake).
include(${CMAKE_CURRENT_SOURCE_DIR}/readme/snippets.cmake)
