#include "fastfrenet/kernels/ordering.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

namespace fastfrenet::kernels {
namespace {

constexpr std::size_t kRadixBits = 8;
constexpr std::size_t kBuckets = std::size_t{1} << kRadixBits;
constexpr std::size_t kPasses = 32 / kRadixBits;
constexpr std::size_t kParallelThreshold = 16384;

/// Cost as an order-preserving 31-bit key (costs are >= 0: weights and terms are non-negative), NaN above +inf,
/// infeasibility in bit 31.
std::uint32_t order_key(bool feasible, double cost) {
  std::uint32_t bits;
  if (std::isnan(cost)) {
    bits = 0x7FFFFFFFu;
  } else {
    const float f = static_cast<float>(std::max(cost, 0.0));
    bits = std::bit_cast<std::uint32_t>(f);
  }
  return (feasible ? 0u : 0x80000000u) | bits;
}

/// Exact comparison of two slots: (infeasible, cost with NaN last, slot).
struct ExactLess {
  const soa::TrajectoryBatch& b;
  static double cost_key(double c) { return std::isnan(c) ? std::numeric_limits<double>::infinity() : c; }
  bool operator()(std::uint32_t x, std::uint32_t y) const {
    if (b.feasible[x] != b.feasible[y]) return b.feasible[x] > b.feasible[y];
    const double cx = cost_key(b.total_cost[x]), cy = cost_key(b.total_cost[y]);
    if (cx != cy) return cx < cy;
    const bool nx = std::isnan(b.total_cost[x]), ny = std::isnan(b.total_cost[y]);
    if (nx != ny) return ny;  // +inf before NaN
    return x < y;
  }
};

void histogram(const std::uint64_t* keys, std::size_t n, std::size_t shift, std::uint32_t* h) {
  std::fill(h, h + kBuckets, 0u);
  for (std::size_t i = 0; i < n; ++i) ++h[(keys[i] >> shift) & (kBuckets - 1)];
}

}  // namespace

void order_trajectories(const soa::TrajectoryBatch& batch, std::vector<std::uint32_t>& order,
                        const Executor* executor, OrderingWorkspace* workspace) {
  OrderingWorkspace local;
  OrderingWorkspace& ws = workspace ? *workspace : local;
  const std::size_t slots = batch.slot_size();
  ws.keys.resize(batch.trajectory_count);
  ws.scratch.resize(batch.trajectory_count);
  std::size_t n = 0;
  for (std::size_t s = 0; s < slots; ++s) {
    if (batch.is_padding(s)) continue;
    ws.keys[n++] = (std::uint64_t{order_key(batch.feasible[s] != 0, batch.total_cost[s])} << 32) | s;
  }
  const bool parallel = executor != nullptr && executor->threads() > 1 && n >= kParallelThreshold;
  const std::size_t chunks = parallel ? static_cast<std::size_t>(executor->threads()) * 4 : 1;
  const std::size_t chunk_len = (n + chunks - 1) / chunks;
  ws.histograms.resize(chunks * kBuckets);

  std::uint64_t* src = ws.keys.data();
  std::uint64_t* dst = ws.scratch.data();
  for (std::size_t pass = 0; pass < kPasses; ++pass) {
    const std::size_t shift = 32 + pass * kRadixBits;
    auto count = [&](std::size_t c0, std::size_t c1) {
      for (std::size_t c = c0; c < c1; ++c) {
        const std::size_t b = std::min(n, c * chunk_len), e = std::min(n, (c + 1) * chunk_len);
        histogram(src + b, e - b, shift, ws.histograms.data() + c * kBuckets);
      }
    };
    if (parallel) executor->for_blocks(chunks, 1, count);
    else count(0, chunks);
    // Exclusive prefix over (bucket, chunk) turns counts into write offsets; skip a pass that moves nothing.
    std::uint32_t offset = 0;
    bool single_bucket = false;
    for (std::size_t k = 0; k < kBuckets; ++k) {
      std::uint32_t bucket_total = 0;
      for (std::size_t c = 0; c < chunks; ++c) {
        const std::uint32_t cnt = ws.histograms[c * kBuckets + k];
        ws.histograms[c * kBuckets + k] = offset;
        offset += cnt;
        bucket_total += cnt;
      }
      if (bucket_total == n) single_bucket = true;
    }
    if (single_bucket) continue;
    auto scatter = [&](std::size_t c0, std::size_t c1) {
      for (std::size_t c = c0; c < c1; ++c) {
        std::uint32_t* off = ws.histograms.data() + c * kBuckets;
        const std::size_t b = std::min(n, c * chunk_len), e = std::min(n, (c + 1) * chunk_len);
        for (std::size_t i = b; i < e; ++i) dst[off[(src[i] >> shift) & (kBuckets - 1)]++] = src[i];
      }
    };
    if (parallel) executor->for_blocks(chunks, 1, scatter);
    else scatter(0, chunks);
    std::swap(src, dst);
  }

  order.resize(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(src[i] & 0xFFFFFFFFu);
  // Runs of equal float keys: restore the exact double order (runs are short; whole-run sort is cheap).
  const ExactLess less{batch};
  std::size_t i = 0;
  while (i < n) {
    std::size_t j = i + 1;
    while (j < n && (src[j] >> 32) == (src[i] >> 32)) ++j;
    if (j - i > 1) std::sort(order.begin() + static_cast<std::ptrdiff_t>(i), order.begin() + static_cast<std::ptrdiff_t>(j), less);
    i = j;
  }
}

void select_best(const soa::TrajectoryBatch& batch, std::size_t k, std::vector<std::uint32_t>& best) {
  best.clear();
  best.reserve(batch.trajectory_count);
  for (std::size_t s = 0; s < batch.slot_size(); ++s)
    if (!batch.is_padding(s)) best.push_back(static_cast<std::uint32_t>(s));
  const ExactLess less{batch};
  k = std::min(k, best.size());
  if (k < best.size()) {
    std::nth_element(best.begin(), best.begin() + static_cast<std::ptrdiff_t>(k), best.end(), less);
    best.resize(k);
  }
  std::sort(best.begin(), best.end(), less);
}

}  // namespace fastfrenet::kernels
