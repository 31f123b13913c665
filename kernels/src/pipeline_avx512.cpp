// The lane-generic kernels compiled for avx512 (this file alone is built with the avx512 flags; see target.hpp).
#define FASTFRENET_TARGET avx512
#include "fastfrenet/kernels/obstacle_stage.hpp"
#include "fastfrenet/kernels/pipeline.hpp"
#include "kernel_table.hpp"

namespace fastfrenet::kernels::detail {

#define FASTFRENET_DEFINE_KERNELS(prec, ...)                                                                    \
  void evaluate_groups_avx512_##prec(const BatchPointers& b, const ReferencePathView& p,                         \
                                 const EvaluationSettings& s, const PointSink* sink, std::size_t g0,           \
                                 std::size_t g1) {                                                            \
    avx512::evaluate_groups<__VA_ARGS__>(b, p, s, sink, g0, g1);                                                       \
  }                                                                                                          \
  void obstacle_groups_avx512_##prec(const BatchPointers& b, const ReferencePathView& p,                         \
                                 const EvaluationSettings& s, const ObstaclePointers& o, std::size_t g0,       \
                                 std::size_t g1) {                                                            \
    avx512::obstacle_groups<__VA_ARGS__>(b, p, s, o, g0, g1);                                                          \
  }                                                                                                          \
  void screen_groups_avx512_##prec(const BatchPointers& b, const ReferencePathView& p,                           \
                               const EvaluationSettings& s, const ScreenPointers& o, std::size_t g0,           \
                               std::size_t g1) {                                                              \
    avx512::screen_groups<__VA_ARGS__>(b, p, s, o, g0, g1);                                                     \
  }
FASTFRENET_DEFINE_KERNELS(f32, xsimd::batch<float, xsimd::avx512bw>)
FASTFRENET_DEFINE_KERNELS(f64, xsimd::batch<double, xsimd::avx512bw>)
#undef FASTFRENET_DEFINE_KERNELS

}  // namespace fastfrenet::kernels::detail
