#pragma once
// Entry points of the per-ISA instantiations of the lane-generic kernels (defined in pipeline_<isa>.cpp), and the
// table that picks them for a Backend (evaluate.cpp).
#include <algorithm>
#include <cstddef>

#include "fastfrenet/kernels/batch_pointers.hpp"
#include "fastfrenet/kernels/executor.hpp"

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
  std::size_t lanes;  ///< the lane width of their vectors (slots per vector; ObstaclePointers::vectors counts in it)
};
/// The kernels of `backend`; throws InvalidInput when its ISA is not supported here.
KernelSet kernel_set(Backend backend);

/// Calls run(g0, g1) over blocks of the groups [0, groups): about 16 blocks per thread of `executor`, or one call
/// without one. Groups are independent, so the results do not depend on the thread count.
template <class F>
void for_groups(std::size_t groups, const Executor* executor, const F& run) {
  if (executor != nullptr && executor->threads() > 1) {
    const std::size_t grain = std::max<std::size_t>(1, groups / (static_cast<std::size_t>(executor->threads()) * 16));
    executor->for_blocks(groups, grain, run);
  } else {
    run(0, groups);
  }
}

}  // namespace fastfrenet::kernels::detail
