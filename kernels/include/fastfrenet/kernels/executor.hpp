#pragma once
/// \file
/// Executor: persistent worker threads (a oneTBB task arena) shared by every parallel stage.

#include <cstddef>
#include <memory>

namespace fastfrenet::kernels {

/// Runs blocks of an index range on a fixed number of threads. Creating one starts no thread per call: the arena
/// is persistent, so a planner keeps one Executor for its lifetime. Results of every FastFrenet stage are
/// independent of the thread count.
/// The most threads an Executor takes (oneTBB fails far above any real machine's core count).
inline constexpr int kMaxExecutorThreads = 4096;

class Executor {
 public:
  /// threads = 0 uses every core of the machine; more than kMaxExecutorThreads (or < 0) throws InvalidInput.
  explicit Executor(int threads = 0);
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  int threads() const noexcept;

  /// Calls fn(ctx, begin, end) on disjoint blocks covering [0, n), each at least `grain` long (but the last).
  void for_blocks(std::size_t n, std::size_t grain, void (*fn)(void*, std::size_t, std::size_t), void* ctx) const;

  template <class F>
  void for_blocks(std::size_t n, std::size_t grain, const F& f) const {
    for_blocks(n, grain, [](void* c, std::size_t b, std::size_t e) { (*static_cast<const F*>(c))(b, e); },
               const_cast<void*>(static_cast<const void*>(&f)));
  }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fastfrenet::kernels
