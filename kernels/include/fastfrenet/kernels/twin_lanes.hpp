#pragma once
/// \file
/// Twin<L>: two SIMD vectors of lanes used as one lane type of twice the width, for the fused kernel's point loop.
///
/// Why: one point of one vector is a dependent chain of ~80 cycles (lateral polynomial, reciprocal square root and
/// its Newton step, curvature, a division, the checks) of ~120 instructions; the out-of-order window holds about
/// two points of it, so the loop ran at ~45 cycles a point-vector where its instructions alone need ~25
/// (docs/benchmarks.md, "Group tables"). With Twin every operation is issued for two independent vectors back to
/// back, so the CPU has twice the independent work in the same window. The math is unchanged: each half computes
/// exactly what L computes (the same instructions on the same values), so results are bit-identical to L.
///
/// Only the operations the kernel's headers use are provided; every one is the elementwise pair of L's.
/// Host SIMD only (CUDA lanes are scalar).

#include <cstddef>

#include "fastfrenet/kernels/lanes.hpp"
#include "fastfrenet/soa/aligned_column.hpp"

#if !defined(__CUDACC__)

namespace fastfrenet::kernels::FASTFRENET_TARGET {

template <class M>
struct TwinMask {
  M lo, hi;
};

template <class L>
struct Twin {
  using T = lane_value_t<L>;
  static constexpr std::size_t half = lane_width<L>;
  L lo, hi;
  Twin() = default;
  Twin(L a, L b) : lo(a), hi(b) {}
  Twin(T v) : lo(v), hi(v) {}  // NOLINT: broadcast, as L(v)
  static Twin load_aligned(const T* p) { return {L::load_aligned(p), L::load_aligned(p + half)}; }
  void store_aligned(T* p) const {
    lo.store_aligned(p);
    hi.store_aligned(p + half);
  }
  Twin& operator+=(const Twin& o) { return lo += o.lo, hi += o.hi, *this; }
};

template <class L>
struct LaneTraits<Twin<L>> {
  using value_type = lane_value_t<L>;
  using mask_type = TwinMask<lane_mask_t<L>>;
  static constexpr std::size_t width = 2 * lane_width<L>;
  static constexpr bool is_scalar = false;
};

// Arithmetic (Twin with Twin, and with a scalar on either side, as xsimd batches allow).
#define FASTFRENET_TWIN_BINARY(op)                                                                              \
  template <class L>                                                                                            \
  inline Twin<L> operator op(const Twin<L>& a, const Twin<L>& b) {                                              \
    return {a.lo op b.lo, a.hi op b.hi};                                                                        \
  }                                                                                                             \
  template <class L>                                                                                            \
  inline Twin<L> operator op(const Twin<L>& a, lane_value_t<L> s) {                                             \
    return {a.lo op L(s), a.hi op L(s)};                                                                        \
  }                                                                                                             \
  template <class L>                                                                                            \
  inline Twin<L> operator op(lane_value_t<L> s, const Twin<L>& b) {                                             \
    return {L(s) op b.lo, L(s) op b.hi};                                                                        \
  }
FASTFRENET_TWIN_BINARY(+)
FASTFRENET_TWIN_BINARY(-)
FASTFRENET_TWIN_BINARY(*)
FASTFRENET_TWIN_BINARY(/)
#undef FASTFRENET_TWIN_BINARY

template <class L>
inline Twin<L> operator-(const Twin<L>& a) {
  return {-a.lo, -a.hi};
}

#define FASTFRENET_TWIN_COMPARE(op)                                                                             \
  template <class L>                                                                                            \
  inline TwinMask<lane_mask_t<L>> operator op(const Twin<L>& a, const Twin<L>& b) {                             \
    return {a.lo op b.lo, a.hi op b.hi};                                                                        \
  }
FASTFRENET_TWIN_COMPARE(<)
FASTFRENET_TWIN_COMPARE(<=)
FASTFRENET_TWIN_COMPARE(>)
FASTFRENET_TWIN_COMPARE(>=)
FASTFRENET_TWIN_COMPARE(==)
FASTFRENET_TWIN_COMPARE(!=)
#undef FASTFRENET_TWIN_COMPARE

template <class M>
inline TwinMask<M> operator|(const TwinMask<M>& a, const TwinMask<M>& b) {
  return {a.lo | b.lo, a.hi | b.hi};
}
template <class M>
inline TwinMask<M> operator&(const TwinMask<M>& a, const TwinMask<M>& b) {
  return {a.lo & b.lo, a.hi & b.hi};
}
template <class M>
inline TwinMask<M> operator~(const TwinMask<M>& a) {
  return {~a.lo, ~a.hi};
}

// The lane helpers of lanes.hpp that the kernel calls with deduced arguments (more specialised overloads, chosen
// over the generic templates; load, store, broadcast and load_from_double work through load_aligned,
// store_aligned and the broadcasting constructor).
template <class L>
inline Twin<L> fmadd(const Twin<L>& a, const Twin<L>& b, const Twin<L>& c) {
  return {fmadd(a.lo, b.lo, c.lo), fmadd(a.hi, b.hi, c.hi)};
}
template <class L>
inline Twin<L> select(const TwinMask<lane_mask_t<L>>& m, const Twin<L>& a, const Twin<L>& b) {
  return {select(m.lo, a.lo, b.lo), select(m.hi, a.hi, b.hi)};
}
template <class L>
inline Twin<L> abs(const Twin<L>& x) {
  return {abs(x.lo), abs(x.hi)};
}
template <class L>
inline Twin<L> min(const Twin<L>& a, const Twin<L>& b) {
  return {min(a.lo, b.lo), min(a.hi, b.hi)};
}
template <class L>
inline Twin<L> max(const Twin<L>& a, const Twin<L>& b) {
  return {max(a.lo, b.lo), max(a.hi, b.hi)};
}
template <class L>
inline Twin<L> min_where(const TwinMask<lane_mask_t<L>>& m, const Twin<L>& a, const Twin<L>& b) {
  return {min_where<L>(m.lo, a.lo, b.lo), min_where<L>(m.hi, a.hi, b.hi)};
}
template <class L>
inline Twin<L> sqrt_lanes(const Twin<L>& x) {
  return {sqrt_lanes(x.lo), sqrt_lanes(x.hi)};
}
template <class L>
inline Twin<L> rsqrt_full(const Twin<L>& x) {
  return {rsqrt_full(x.lo), rsqrt_full(x.hi)};
}

/// Whether the kernel runs lane type L as Twin<L>: 256-bit vectors (AVX2, the ISA it was measured on), and twice
/// the width dividing a block of soa::kLanePadding slots (groups are padded to whole blocks).
template <class L>
inline constexpr bool twin_lanes_enabled = !is_scalar_lane<L> && sizeof(lane_value_t<L>) == 4 && lane_width<L> == 8 &&
                                           soa::kLanePadding % (2 * lane_width<L>) == 0;

}  // namespace fastfrenet::kernels::FASTFRENET_TARGET

#endif
