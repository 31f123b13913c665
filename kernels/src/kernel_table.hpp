#pragma once
// Entry points of the per-ISA instantiations of the fused kernel (defined in pipeline_<isa>.cpp).
#include "fastfrenet/kernels/batch_pointers.hpp"

namespace fastfrenet::kernels::detail {
#define FASTFRENET_DECLARE_KERNEL(name)                                                                        \
  void name(const BatchPointers&, const ReferencePathView&, const EvaluationSettings&, const PointSink*,         \
            std::size_t, std::size_t);
FASTFRENET_DECLARE_KERNEL(evaluate_groups_scalar_f32)
FASTFRENET_DECLARE_KERNEL(evaluate_groups_scalar_f64)
FASTFRENET_DECLARE_KERNEL(evaluate_groups_avx2_f32)
FASTFRENET_DECLARE_KERNEL(evaluate_groups_avx2_f64)
FASTFRENET_DECLARE_KERNEL(evaluate_groups_avx512_f32)
FASTFRENET_DECLARE_KERNEL(evaluate_groups_avx512_f64)
#undef FASTFRENET_DECLARE_KERNEL
}  // namespace fastfrenet::kernels::detail
