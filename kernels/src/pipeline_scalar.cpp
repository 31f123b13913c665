// The scalar instantiations of the lane-generic kernels: the double one is the reference backend.
#include "fastfrenet/kernels/obstacle_stage.hpp"
#include "fastfrenet/kernels/pipeline.hpp"
#include "kernel_table.hpp"

namespace fastfrenet::kernels::detail {

#define FASTFRENET_DEFINE_KERNELS(prec, ...)                                                                    \
  void evaluate_groups_scalar_##prec(const BatchPointers& b, const ReferencePathView& p,                         \
                                 const EvaluationSettings& s, const PointSink* sink, std::size_t g0,           \
                                 std::size_t g1) {                                                            \
    scalar::evaluate_groups<__VA_ARGS__>(b, p, s, sink, g0, g1);                                                       \
  }                                                                                                          \
  void obstacle_groups_scalar_##prec(const BatchPointers& b, const ReferencePathView& p,                         \
                                 const EvaluationSettings& s, const ObstaclePointers& o, std::size_t g0,       \
                                 std::size_t g1) {                                                            \
    scalar::obstacle_groups<__VA_ARGS__>(b, p, s, o, g0, g1);                                                          \
  }                                                                                                          \
  void screen_groups_scalar_##prec(const BatchPointers& b, const ReferencePathView& p,                           \
                               const EvaluationSettings& s, const ScreenPointers& o, std::size_t g0,           \
                               std::size_t g1) {                                                              \
    scalar::screen_groups<__VA_ARGS__>(b, p, s, o, g0, g1);                                                     \
  }
FASTFRENET_DEFINE_KERNELS(f32, float)
FASTFRENET_DEFINE_KERNELS(f64, double)
#undef FASTFRENET_DEFINE_KERNELS

}  // namespace fastfrenet::kernels::detail
