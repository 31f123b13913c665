# The CUDA backend (fastfrenet::cuda): the fused kernel of kernels/pipeline.hpp compiled by nvcc for the device.
# Built when the CUDA toolkit is found; the machines without a GPU compile it and skip its tests at run time.
#
# The .cu file is an object library that sees the project's headers by include path (it needs none of their link
# dependencies); the library around it links the C++ targets and the CUDA runtime.
# CMake 3.25 does not know that nvcc 12+ accepts C++20; tell it (newer CMake versions know it themselves).
if(NOT CMAKE_CUDA20_STANDARD_COMPILE_OPTION)
  set(CMAKE_CUDA20_STANDARD_COMPILE_OPTION "-std=c++20")
  set(CMAKE_CUDA20_EXTENSION_COMPILE_OPTION "-std=c++20")
  list(APPEND CMAKE_CUDA_COMPILE_FEATURES cuda_std_20)
  set(CMAKE_CUDA20_COMPILE_FEATURES cuda_std_20)
endif()
add_library(fastfrenet_cuda_objects OBJECT src/evaluator.cu)
set_target_properties(fastfrenet_cuda_objects PROPERTIES CUDA_ARCHITECTURES "${FASTFRENET_CUDA_ARCHITECTURES}"
  CUDA_STANDARD 20 CUDA_STANDARD_REQUIRED ON CUDA_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
target_include_directories(fastfrenet_cuda_objects PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/kernels/include ${PROJECT_SOURCE_DIR}/soa/include)
# --expt-relaxed-constexpr: the shared math uses constexpr standard functions (std::numeric_limits, std::span) in
# device code. --fmad=false: no multiply-add contraction, so the device computes exactly the scalar float backend's
# operations (the CPU's scalar build has no FMA either) and the tests can demand equal verdicts.
target_compile_options(fastfrenet_cuda_objects PRIVATE --expt-relaxed-constexpr --fmad=false
  --Werror cross-execution-space-call)  # a host-only call from device code is an error, not a warning

add_library(fastfrenet_cuda STATIC $<TARGET_OBJECTS:fastfrenet_cuda_objects>)
add_library(fastfrenet::cuda ALIAS fastfrenet_cuda)
set_target_properties(fastfrenet_cuda PROPERTIES EXPORT_NAME cuda OUTPUT_NAME fastfrenet_cuda LINKER_LANGUAGE CXX)
target_include_directories(fastfrenet_cuda PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(fastfrenet_cuda PUBLIC fastfrenet::kernels PRIVATE $<BUILD_INTERFACE:CUDA::cudart_static>)
target_compile_definitions(fastfrenet_cuda INTERFACE FASTFRENET_HAVE_CUDA)
# Not exported: an installed consumer would need the CUDA toolkit's CMake targets as well.
