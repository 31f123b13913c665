// The fused kernel compiled for avx512 (this file alone is built with the avx512 flags; see target.hpp).
#define FASTFRENET_TARGET avx512
#include "fastfrenet/kernels/pipeline.hpp"
#include "kernel_table.hpp"

namespace fastfrenet::kernels::detail {

void evaluate_groups_avx512_f32(const BatchPointers& b, const ReferencePathView& p, const EvaluationSettings& s,
                             const PointSink* sink, std::size_t g0, std::size_t g1) {
  avx512::evaluate_groups<xsimd::batch<float, xsimd::avx512bw>>(b, p, s, sink, g0, g1);
}

void evaluate_groups_avx512_f64(const BatchPointers& b, const ReferencePathView& p, const EvaluationSettings& s,
                             const PointSink* sink, std::size_t g0, std::size_t g1) {
  avx512::evaluate_groups<xsimd::batch<double, xsimd::avx512bw>>(b, p, s, sink, g0, g1);
}

}  // namespace fastfrenet::kernels::detail
