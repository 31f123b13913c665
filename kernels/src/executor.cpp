#include "fastfrenet/kernels/executor.hpp"

#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "fastfrenet/kernels/errors.hpp"

namespace fastfrenet::kernels {

struct Executor::Impl {
  explicit Impl(int n) : threads(n), arena(n) {}
  int threads;
  tbb::task_arena arena;
};

Executor::Executor(int threads) {
  if (threads < 0) throw InvalidInput("Executor: threads must be >= 0 (0 = all cores), got " + std::to_string(threads));
  // oneTBB crashes inside its arena for thread counts of 10^5 and more; no machine this runs on has that many.
  if (threads > kMaxExecutorThreads)
    throw InvalidInput("Executor: at most " + std::to_string(kMaxExecutorThreads) + " threads, got " +
                       std::to_string(threads));
  const int n = threads == 0 ? tbb::info::default_concurrency() : threads;
  impl_ = std::make_unique<Impl>(n);
  impl_->arena.initialize();
}

Executor::~Executor() = default;

int Executor::threads() const noexcept { return impl_->threads; }

void Executor::for_blocks(std::size_t n, std::size_t grain, void (*fn)(void*, std::size_t, std::size_t),
                          void* ctx) const {
  if (n == 0) return;
  if (impl_->threads == 1 || n <= grain) {
    fn(ctx, 0, n);
    return;
  }
  impl_->arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain == 0 ? 1 : grain),
                      [&](const tbb::blocked_range<std::size_t>& r) { fn(ctx, r.begin(), r.end()); });
  });
}

}  // namespace fastfrenet::kernels
