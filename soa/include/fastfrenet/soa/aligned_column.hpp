#pragma once
/// \file
/// Aligned, padded storage for structure-of-arrays columns.

#include <atomic>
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

/// Allocator returning kColumnAlignment-aligned memory (std::vector keeps its usual semantics).
///
/// Large columns are additionally *staggered*: each starts at a different cache-line offset within a 4 KiB page.
/// Without this, glibc serves every large column with mmap at the same page offset, so the ~30 columns a kernel
/// streams through at once alias in the same L1 sets (measured: sampling level 5 took 2.1 ms instead of 0.7 ms).
template <class T>
struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() noexcept = default;
  template <class U>
  AlignedAllocator(const AlignedAllocator<U>&) noexcept {}

  static constexpr std::size_t kStaggerFrom = 64 * 1024;  // bytes
  static constexpr std::size_t kPage = 4096;

  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kStaggerFrom) {
      return static_cast<T*>(::operator new(round_up(bytes), std::align_val_t{kColumnAlignment}));
    }
    // [raw ... | header (raw pointer) | column ...], column offset in [64, 4096) by 64-byte steps.
    const std::size_t offset = kColumnAlignment * (1 + next_stagger() % (kPage / kColumnAlignment - 1));
    auto* raw = static_cast<unsigned char*>(::operator new(bytes + kPage, std::align_val_t{kColumnAlignment}));
    unsigned char* column = raw + offset;
    reinterpret_cast<void**>(column)[-1] = raw;
    return reinterpret_cast<T*>(column);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (n * sizeof(T) < kStaggerFrom) {
      ::operator delete(p, std::align_val_t{kColumnAlignment});
      return;
    }
    ::operator delete(reinterpret_cast<void**>(p)[-1], std::align_val_t{kColumnAlignment});
  }

  template <class U>
  bool operator==(const AlignedAllocator<U>&) const noexcept { return true; }

 private:
  static std::size_t round_up(std::size_t bytes) {
    return (bytes + kColumnAlignment - 1) / kColumnAlignment * kColumnAlignment;
  }
  static std::size_t next_stagger() {
    static std::atomic<std::size_t> counter{0};
    return counter.fetch_add(23, std::memory_order_relaxed);  // 23 and 63 are coprime: all offsets in turn
  }
};

/// One SoA column: contiguous, 64-byte aligned.
template <class T>
using Column = std::vector<T, AlignedAllocator<T>>;

}  // namespace fastfrenet::soa
