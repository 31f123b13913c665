add_library(fastfrenet_kernels
  src/errors.cpp src/executor.cpp src/evaluate.cpp src/obstacles.cpp src/ordering.cpp src/pipeline_scalar.cpp)
add_library(fastfrenet::kernels ALIAS fastfrenet_kernels)
set_target_properties(fastfrenet_kernels PROPERTIES EXPORT_NAME kernels OUTPUT_NAME fastfrenet_kernels)
target_include_directories(fastfrenet_kernels PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(fastfrenet_kernels PUBLIC fastfrenet::soa xsimd PRIVATE TBB::tbb $<BUILD_INTERFACE:fastfrenet_flags>)

# Per-ISA translation units: only these files get wider-ISA flags; dispatch happens at run time (evaluate.cpp).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  if(FASTFRENET_SIMD_AVX2)
    target_sources(fastfrenet_kernels PRIVATE src/pipeline_avx2.cpp)
    set_source_files_properties(src/pipeline_avx2.cpp PROPERTIES COMPILE_OPTIONS "${FASTFRENET_AVX2_FLAGS}")
    target_compile_definitions(fastfrenet_kernels PRIVATE FASTFRENET_HAVE_AVX2)
  endif()
  if(FASTFRENET_SIMD_AVX512)
    target_sources(fastfrenet_kernels PRIVATE src/pipeline_avx512.cpp)
    set_source_files_properties(src/pipeline_avx512.cpp PROPERTIES COMPILE_OPTIONS "${FASTFRENET_AVX512_FLAGS}")
    target_compile_definitions(fastfrenet_kernels PRIVATE FASTFRENET_HAVE_AVX512)
  endif()
endif()

install(TARGETS fastfrenet_kernels EXPORT fastfrenetTargets)
install(DIRECTORY include/ DESTINATION include)
