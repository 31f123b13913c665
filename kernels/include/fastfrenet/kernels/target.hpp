#pragma once
/// \file
/// Per-target namespace for the lane-generic kernel math.
///
/// The math headers (lanes, polynomial, path_lookup, werling, pipeline) are compiled once per instruction set, in
/// translation units built with different flags (kernels/src/pipeline_*.cpp). Inline code compiled with AVX-512
/// flags must never be merged by the linker with the baseline copy of the same function, so each translation unit
/// puts the math into its own namespace, `fastfrenet::kernels::FASTFRENET_TARGET` (as Highway's HWY_NAMESPACE).
/// Code that includes these headers without defining FASTFRENET_TARGET gets `scalar`, compiled with the baseline
/// flags of the project: that is the scalar reference backend, and what tests and the sampler use.

#ifndef FASTFRENET_TARGET
#define FASTFRENET_TARGET scalar
#endif

#if defined(__CUDACC__)
#define FASTFRENET_HD __host__ __device__
#else
#define FASTFRENET_HD
#endif

/// Forces inlining of the small lane-generic helpers and of the per-point lambda of the fused kernel (GCC would
/// otherwise call it out of line and pass the SIMD registers through memory).
#if defined(__GNUC__)
#define FASTFRENET_INLINE __attribute__((always_inline))
#else
#define FASTFRENET_INLINE
#endif
