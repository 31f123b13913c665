#pragma once
// Entry points of the per-ISA instantiations of the lane-generic kernels (defined in pipeline_<isa>.cpp), and the
// table that picks them for a Backend (evaluate.cpp).
#include "fastfrenet/kernels/batch_pointers.hpp"

namespace fastfrenet::kernels::detail {

/// The obstacle stage over groups [g0, g1).
using ObstacleKernel = void (*)(const BatchPointers&, const ReferencePathView&, const EvaluationSettings&,
                                const ObstaclePointers&, std::size_t g0, std::size_t g1);

/// The collision screen over groups [g0, g1).
using ScreenKernel = void (*)(const BatchPointers&, const ReferencePathView&, const EvaluationSettings&,
                              const ScreenPointers&, std::size_t g0, std::size_t g1);

#define FASTFRENET_DECLARE_KERNELS(isa, prec)                                                                    \
  void evaluate_groups_##isa##_##prec(const BatchPointers&, const ReferencePathView&, const EvaluationSettings&, \
                                      const PointSink*, std::size_t, std::size_t);                              \
  void obstacle_groups_##isa##_##prec(const BatchPointers&, const ReferencePathView&, const EvaluationSettings&, \
                                      const ObstaclePointers&, std::size_t, std::size_t);                       \
  void screen_groups_##isa##_##prec(const BatchPointers&, const ReferencePathView&, const EvaluationSettings&,   \
                                    const ScreenPointers&, std::size_t, std::size_t);
FASTFRENET_DECLARE_KERNELS(scalar, f32)
FASTFRENET_DECLARE_KERNELS(scalar, f64)
FASTFRENET_DECLARE_KERNELS(avx2, f32)
FASTFRENET_DECLARE_KERNELS(avx2, f64)
FASTFRENET_DECLARE_KERNELS(avx512, f32)
FASTFRENET_DECLARE_KERNELS(avx512, f64)
#undef FASTFRENET_DECLARE_KERNELS

struct KernelSet {
  GroupKernel evaluate;
  ObstacleKernel obstacles;
  ScreenKernel screen;
};
/// The kernels of `backend`; throws InvalidInput when its ISA is not supported here.
KernelSet kernel_set(Backend backend);

}  // namespace fastfrenet::kernels::detail
