#pragma once
/// \file
/// The lane-type layer: every kernel is written once over a lane type L, which is a scalar (`double`, `float`) or
/// an `xsimd::batch<T, Arch>`. These helpers give both the same spelling; the math headers use nothing else.

#include <cmath>
#include <cstddef>
#include <type_traits>

#include "fastfrenet/kernels/target.hpp"

// CUDA device code has scalar lanes only: xsimd is neither included nor named there.
#if defined(__CUDACC__)
#define FASTFRENET_SIMD_ONLY(...)
#else
#define FASTFRENET_SIMD_ONLY(...) __VA_ARGS__
#include <xsimd/xsimd.hpp>
#if defined(__AVX2__) || defined(__AVX512F__)
#include <immintrin.h>
#endif
#endif

namespace fastfrenet::kernels::FASTFRENET_TARGET {

template <class L>
struct LaneTraits {  // scalar lanes
  using value_type = L;
  using mask_type = bool;
  static constexpr std::size_t width = 1;
  static constexpr bool is_scalar = true;
};

#if !defined(__CUDACC__)
template <class T, class A>
struct LaneTraits<xsimd::batch<T, A>> {
  using value_type = T;
  using mask_type = xsimd::batch_bool<T, A>;
  static constexpr std::size_t width = xsimd::batch<T, A>::size;
  static constexpr bool is_scalar = false;
};
#endif

template <class L>
using lane_value_t = typename LaneTraits<L>::value_type;
template <class L>
using lane_mask_t = typename LaneTraits<L>::mask_type;
template <class L>
inline constexpr std::size_t lane_width = LaneTraits<L>::width;
template <class L>
inline constexpr bool is_scalar_lane = LaneTraits<L>::is_scalar;

template <class L>
FASTFRENET_HD inline L broadcast(lane_value_t<L> v) {
  return L(v);
}

template <class L>
FASTFRENET_HD inline L load(const lane_value_t<L>* p) {
  if constexpr (is_scalar_lane<L>) return *p;
  else return L::load_aligned(p);
}

template <class L>
FASTFRENET_HD inline void store(L v, lane_value_t<L>* p) {
  if constexpr (is_scalar_lane<L>) *p = v;
  else v.store_aligned(p);
}

/// Loads lane_width<L> values from a double column, converting to the lane precision.
template <class L>
FASTFRENET_HD inline L load_from_double(const double* p) {
  using T = lane_value_t<L>;
  if constexpr (is_scalar_lane<L>) {
    return static_cast<T>(*p);
  } else if constexpr (std::is_same_v<T, double>) {
    return L::load_aligned(p);
  } else {
    alignas(64) T tmp[lane_width<L>];
    for (std::size_t k = 0; k < lane_width<L>; ++k) tmp[k] = static_cast<T>(p[k]);
    return L::load_aligned(tmp);
  }
}

/// a * b + c, fused (one rounding) on the SIMD backends. xsimd 8.1 has no AVX-512 fma kernel: its generic one is
/// a * b + c, which GCC contracts or not depending on the context (a product of two broadcasts it folds to one
/// scalar product first), so the same expression rounded differently in two inlined copies of the kernel. The
/// intrinsic makes every copy fused, as fma3<avx2> is.
template <class L>
FASTFRENET_HD inline L fmadd(L a, L b, L c) {
  if constexpr (is_scalar_lane<L>) return a * b + c;
#if !defined(__CUDACC__) && defined(__AVX512F__)
  else if constexpr (std::is_same_v<L, xsimd::batch<float, xsimd::avx512bw>>) {
    return _mm512_fmadd_ps(a, b, c);
  } else if constexpr (std::is_same_v<L, xsimd::batch<double, xsimd::avx512bw>>) {
    return _mm512_fmadd_pd(a, b, c);
  }
#endif
  FASTFRENET_SIMD_ONLY(else return xsimd::fma(a, b, c);)
}

template <class L>
FASTFRENET_HD inline L select(lane_mask_t<L> m, L a, L b) {
  if constexpr (is_scalar_lane<L>) return m ? a : b;
  FASTFRENET_SIMD_ONLY(else return xsimd::select(m, a, b);)
}

template <class L>
FASTFRENET_HD inline L abs(L x) {
  if constexpr (is_scalar_lane<L>) return std::abs(x);
  FASTFRENET_SIMD_ONLY(else return xsimd::abs(x);)
}

template <class L>
FASTFRENET_HD inline L min(L a, L b) {
  if constexpr (is_scalar_lane<L>) return a < b ? a : b;
  FASTFRENET_SIMD_ONLY(else return xsimd::min(a, b);)
}

template <class L>
FASTFRENET_HD inline L max(L a, L b) {
  if constexpr (is_scalar_lane<L>) return a > b ? a : b;
  FASTFRENET_SIMD_ONLY(else return xsimd::max(a, b);)
}

/// min(a, b) where m is set, a elsewhere: the running first-violation index update. One masked instruction on
/// AVX-512 (instead of a masked broadcast, a register copy and a min).
template <class L>
FASTFRENET_HD inline L min_where(lane_mask_t<L> m, L a, L b) {
  if constexpr (is_scalar_lane<L>) {
    return m && b < a ? b : a;
  }
#if !defined(__CUDACC__) && defined(__AVX512F__)
  else if constexpr (std::is_same_v<L, xsimd::batch<float, xsimd::avx512bw>>) {
    return _mm512_mask_min_ps(a, m, a, b);
  } else if constexpr (std::is_same_v<L, xsimd::batch<double, xsimd::avx512bw>>) {
    return _mm512_mask_min_pd(a, m, a, b);
  }
#endif
  else {
    FASTFRENET_SIMD_ONLY(return xsimd::select(m, xsimd::min(a, b), a);)
  }
}

template <class L>
FASTFRENET_HD inline L atan2(L y, L x) {
  if constexpr (is_scalar_lane<L>) return std::atan2(y, x);
  FASTFRENET_SIMD_ONLY(else return xsimd::atan2(y, x);)
}

template <class L>
FASTFRENET_HD inline L exp_lanes(L x) {
  if constexpr (is_scalar_lane<L>) return std::exp(x);
  FASTFRENET_SIMD_ONLY(else return xsimd::exp(x);)
}

template <class L>
FASTFRENET_HD inline L sqrt_lanes(L x) {
  if constexpr (is_scalar_lane<L>) return std::sqrt(x);
  FASTFRENET_SIMD_ONLY(else return xsimd::sqrt(x);)
}

template <class L>
FASTFRENET_HD inline bool any_lane(lane_mask_t<L> m) {
  if constexpr (is_scalar_lane<L>) return m;
  FASTFRENET_SIMD_ONLY(else return xsimd::any(m);)
}

template <class L>
FASTFRENET_HD inline lane_value_t<L> reduce_min_lanes(L x) {
  if constexpr (is_scalar_lane<L>) {
    return x;
  } else {
    alignas(64) lane_value_t<L> v[lane_width<L>];
    x.store_aligned(v);
    lane_value_t<L> m = v[0];
    for (std::size_t j = 1; j < lane_width<L>; ++j) m = v[j] < m ? v[j] : m;
    return m;
  }
}

template <class L>
FASTFRENET_HD inline lane_value_t<L> reduce_max_lanes(L x) {
  if constexpr (is_scalar_lane<L>) {
    return x;
  } else {  // xsimd 8.1 has no reduce_max
    alignas(64) lane_value_t<L> v[lane_width<L>];
    x.store_aligned(v);
    lane_value_t<L> m = v[0];
    for (std::size_t j = 1; j < lane_width<L>; ++j) m = v[j] > m ? v[j] : m;
    return m;
  }
}

/// The number of set lanes of a mask (for profiling counters; not meant for hot paths).
template <class L>
FASTFRENET_HD inline unsigned count_lanes(lane_mask_t<L> m) {
  if constexpr (is_scalar_lane<L>) {
    return m ? 1u : 0u;
  } else {
    using T = lane_value_t<L>;
    alignas(64) T v[lane_width<L>];
    select(m, broadcast<L>(T(1)), broadcast<L>(T(0))).store_aligned(v);
    unsigned n = 0;
    for (std::size_t j = 0; j < lane_width<L>; ++j) n += v[j] != T(0) ? 1u : 0u;
    return n;
  }
}

template <class L>
FASTFRENET_HD inline bool all_lanes(lane_mask_t<L> m) {
  if constexpr (is_scalar_lane<L>) return m;
  FASTFRENET_SIMD_ONLY(else return xsimd::all(m);)
}

/// One Newton step for 1/sqrt(x): r <- r (3 - x r^2) / 2.
template <class L>
FASTFRENET_HD inline L rsqrt_newton(L x, L r) {
  using T = lane_value_t<L>;
  const L half_x = x * broadcast<L>(T(0.5));
  return r * fmadd(-half_x, r * r, broadcast<L>(T(1.5)));
}

/// 1/sqrt(x) to (nearly) full precision of the lane type (named apart from xsimd::rsqrt, which ADL would prefer).
/// xsimd 8.1's rsqrt is not used: on AVX-512 it emits AVX-512ER (Xeon Phi only), and on AVX it is ~12 bits in double.
template <class L>
FASTFRENET_HD inline L rsqrt_full(L x) {
  using T = lane_value_t<L>;
  if constexpr (is_scalar_lane<L>) {
    return T(1) / std::sqrt(x);
  }
#if !defined(__CUDACC__) && defined(__AVX512F__)
  else if constexpr (std::is_same_v<L, xsimd::batch<float, xsimd::avx512bw>>) {
    return rsqrt_newton(x, L(_mm512_rsqrt14_ps(x)));
  } else if constexpr (std::is_same_v<L, xsimd::batch<double, xsimd::avx512bw>>) {
    return rsqrt_newton(x, rsqrt_newton(x, L(_mm512_rsqrt14_pd(x))));
  }
#endif
#if !defined(__CUDACC__) && defined(__AVX2__)
  else if constexpr (std::is_same_v<L, xsimd::batch<float, xsimd::fma3<xsimd::avx2>>>) {
    return rsqrt_newton(x, L(_mm256_rsqrt_ps(x)));
  }
#endif
  else {
    FASTFRENET_SIMD_ONLY(return broadcast<L>(T(1)) / xsimd::sqrt(x);)
  }
}

/// 1/x to (nearly) full precision of the lane type for x >= 1e-30 (no division instruction on AVX-512 and AVX2
/// float: an approximate reciprocal and one Newton step, relative error ~1e-7).
template <class L>
FASTFRENET_HD inline L reciprocal(L x) {
  using T = lane_value_t<L>;
  if constexpr (is_scalar_lane<L>) {
    return T(1) / x;
  }
#if !defined(__CUDACC__) && defined(__AVX512F__)
  else if constexpr (std::is_same_v<L, xsimd::batch<float, xsimd::avx512bw>>) {
    const L r = _mm512_rcp14_ps(x);
    return r * fmadd(-x, r, broadcast<L>(T(2)));
  }
#endif
#if !defined(__CUDACC__) && defined(__AVX2__)
  else if constexpr (std::is_same_v<L, xsimd::batch<float, xsimd::fma3<xsimd::avx2>>>) {
    const L r = _mm256_rcp_ps(x);
    return r * fmadd(-x, r, broadcast<L>(T(2)));
  }
#endif
  else {
    return broadcast<L>(T(1)) / x;
  }
}

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET
