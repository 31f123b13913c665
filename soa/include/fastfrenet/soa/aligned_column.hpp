#pragma once
/// \file
/// Aligned, padded storage for structure-of-arrays columns.

#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

namespace fastfrenet::soa {

/// Byte alignment of every column: one cache line, also the widest vector register (AVX-512).
inline constexpr std::size_t kColumnAlignment = 64;

/// Number of lanes every group of trajectories is padded to: the widest SIMD width in lanes (16 floats in AVX-512).
/// Narrower backends simply process several vectors per padded group.
inline constexpr std::size_t kLanePadding = 16;

/// Rounds n up to a multiple of kLanePadding.
constexpr std::size_t pad_to_lanes(std::size_t n) noexcept {
  return (n + kLanePadding - 1) / kLanePadding * kLanePadding;
}

/// Minimal allocator returning kColumnAlignment-aligned memory (std::vector keeps its usual semantics).
template <class T>
struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() noexcept = default;
  template <class U>
  AlignedAllocator(const AlignedAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    const std::size_t bytes = (n * sizeof(T) + kColumnAlignment - 1) / kColumnAlignment * kColumnAlignment;
    void* p = ::operator new(bytes, std::align_val_t{kColumnAlignment});
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t{kColumnAlignment}); }

  template <class U>
  bool operator==(const AlignedAllocator<U>&) const noexcept { return true; }
};

/// One SoA column: contiguous, 64-byte aligned.
template <class T>
using Column = std::vector<T, AlignedAllocator<T>>;

}  // namespace fastfrenet::soa
