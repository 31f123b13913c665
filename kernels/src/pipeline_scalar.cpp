// The scalar instantiations of the fused kernel: the double one is the reference backend.
#include "fastfrenet/kernels/pipeline.hpp"
#include "kernel_table.hpp"

namespace fastfrenet::kernels::detail {

void evaluate_groups_scalar_f32(const BatchPointers& b, const ReferencePathView& p, const EvaluationSettings& s,
                                const PointSink* sink, std::size_t g0, std::size_t g1) {
  scalar::evaluate_groups<float>(b, p, s, sink, g0, g1);
}

void evaluate_groups_scalar_f64(const BatchPointers& b, const ReferencePathView& p, const EvaluationSettings& s,
                                const PointSink* sink, std::size_t g0, std::size_t g1) {
  scalar::evaluate_groups<double>(b, p, s, sink, g0, g1);
}

}  // namespace fastfrenet::kernels::detail
