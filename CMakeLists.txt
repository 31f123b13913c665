cmake_minimum_required(VERSION 3.25)
project(fastfrenet VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Data-parallel sampling-based Frenet motion planning (FRENETIX) kernels and planner")

option(FASTFRENET_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FASTFRENET_BUILD_BENCHMARKS "Build Google Benchmark timings and fastfrenet-bench" ON)
option(FASTFRENET_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FASTFRENET_SIMD_AVX2 "Compile the AVX2+FMA kernel translation unit (chosen at run time)" ON)
option(FASTFRENET_SIMD_AVX512 "Compile the AVX-512 kernel translation unit (chosen at run time)" ON)
set(FASTFRENET_CUDA "AUTO" CACHE STRING "Build the CUDA backend: AUTO (when the toolkit is found), ON, OFF")
set(FASTFRENET_CUDA_ARCHITECTURES "80;90" CACHE STRING "CUDA architectures of the CUDA backend (Ampere, Hopper)")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(FastFrenetFlags)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(xsimd REQUIRED)
# Debian's xsimd 8.1 package config names a link dependency 'xtl' that xsimd does not use and that is absent.
if(TARGET xsimd AND NOT TARGET xtl)
  set_property(TARGET xsimd PROPERTY INTERFACE_LINK_LIBRARIES "")
endif()
find_package(TBB REQUIRED)
find_package(pugixml REQUIRED)
find_package(yaml-cpp REQUIRED)

# The shared CommonRoad scenarios (outside the repository) for tests and benchmarks; both skip what needs them when
# the folder is absent.
set(_shared "${PROJECT_SOURCE_DIR}/../shared/scenarios")
if(NOT EXISTS "${_shared}" AND EXISTS "/work/shared/scenarios")
  set(_shared "/work/shared/scenarios")  # clean clones elsewhere on the development machines
endif()
set(FASTFRENET_SHARED_SCENARIOS "${_shared}" CACHE PATH "Folder with the shared CommonRoad scenarios and index.json")

add_subdirectory(soa)
add_subdirectory(kernels)
# The CUDA backend: nvcc is installed on the development machines (which have no GPU); CI compiles it there.
set(FASTFRENET_HAVE_CUDA OFF)
if(NOT FASTFRENET_CUDA STREQUAL "OFF")
  include(CheckLanguage)
  if(NOT DEFINED CMAKE_CUDA_COMPILER AND EXISTS /usr/local/cuda/bin/nvcc)
    set(CMAKE_CUDA_COMPILER /usr/local/cuda/bin/nvcc)
  endif()
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    enable_language(CUDA)
    find_package(CUDAToolkit REQUIRED)
    set(FASTFRENET_HAVE_CUDA ON)
    add_subdirectory(kernels/cuda)
  elseif(FASTFRENET_CUDA STREQUAL "ON")
    message(FATAL_ERROR "FASTFRENET_CUDA=ON but no CUDA compiler was found")
  else()
    message(STATUS "CUDA toolkit not found: the CUDA backend is not built")
  endif()
endif()
add_subdirectory(planner)
add_subdirectory(viz)
add_subdirectory(apps)

if(FASTFRENET_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(FASTFRENET_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

include(FastFrenetInstall)
