# Compiler flags shared by every FastFrenet target (through the fastfrenet_flags interface target).
add_library(fastfrenet_flags INTERFACE)
target_compile_options(fastfrenet_flags INTERFACE
  -Wall -Wextra -Wpedantic
  # Vectorised sqrt and branch-free selects without -ffast-math (which changes results): docs/architecture.md.
  -fno-math-errno -fno-trapping-math)
if(FASTFRENET_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FASTFRENET_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  target_compile_options(fastfrenet_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(fastfrenet_flags INTERFACE -fsanitize=address,undefined)
elseif(FASTFRENET_SANITIZE)
  target_compile_options(fastfrenet_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(fastfrenet_flags INTERFACE -fsanitize=address,undefined)
endif()

# Per-ISA flags for the kernel translation units that are selected at run time (kernels/src/dispatch.cpp).
set(FASTFRENET_AVX2_FLAGS -mavx2 -mfma -mbmi2)
# GCC 12 warns falsely inside its own avx512fintrin.h (maybe-uninitialized), hence the -Wno.
set(FASTFRENET_AVX512_FLAGS -mavx512f -mavx512bw -mavx512dq -mavx512vl -mavx2 -mfma -mbmi2 -Wno-uninitialized)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND FASTFRENET_AVX512_FLAGS -Wno-maybe-uninitialized)
endif()
