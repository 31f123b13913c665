// The fused kernel compiled for avx2 (this file alone is built with the avx2 flags; see target.hpp).
#define FASTFRENET_TARGET avx2
#include "fastfrenet/kernels/pipeline.hpp"
#include "kernel_table.hpp"

namespace fastfrenet::kernels::detail {

void evaluate_groups_avx2_f32(const BatchPointers& b, const ReferencePathView& p, const EvaluationSettings& s,
                             const PointSink* sink, std::size_t g0, std::size_t g1) {
  avx2::evaluate_groups<xsimd::batch<float, xsimd::fma3<xsimd::avx2>>>(b, p, s, sink, g0, g1);
}

void evaluate_groups_avx2_f64(const BatchPointers& b, const ReferencePathView& p, const EvaluationSettings& s,
                             const PointSink* sink, std::size_t g0, std::size_t g1) {
  avx2::evaluate_groups<xsimd::batch<double, xsimd::fma3<xsimd::avx2>>>(b, p, s, sink, g0, g1);
}

}  // namespace fastfrenet::kernels::detail
