#include "fastfrenet/kernels/ordering.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "fastfrenet/kernels/errors.hpp"

namespace fastfrenet::kernels {
namespace {

// LSD radix sort on the high 32 bits of (key << 32 | slot), all histograms from one read of the keys, passes
// skipped when every key has the same digit. Digit width by size (measured): 8 bits (256 write streams stay in L1)
// for small sets, 11/11/10 bits (one pass less) from 16k keys on.
struct RadixPlan {
  std::size_t passes;
  std::size_t bits[4];
  std::size_t shift[4];
};
constexpr RadixPlan kSmallPlan{4, {8, 8, 8, 8}, {32, 40, 48, 56}};
constexpr RadixPlan kLargePlan{3, {11, 11, 10, 0}, {32, 43, 54, 0}};
constexpr std::size_t kLargeFrom = 16384;
constexpr std::size_t kBuckets = std::size_t{1} << 11;  // per pass, enough for either plan
constexpr std::size_t kMaxPasses = 4;
constexpr std::size_t kParallelThreshold = 16384;
// Below this many keys a comparison sort is faster: the radix passes' 4 x 256 counters cost ~2 us however few
// the keys (level 0: 48).
constexpr std::size_t kComparisonSortBelow = 256;

inline std::size_t digit(std::uint64_t key, const RadixPlan& plan, std::size_t pass) {
  return (key >> plan.shift[pass]) & ((std::size_t{1} << plan.bits[pass]) - 1);
}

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

/// Counts the digits of all passes for keys[0, n) into h[pass * kBuckets + digit].
void histograms(const std::uint64_t* keys, std::size_t n, const RadixPlan& plan, std::uint32_t* h) {
  for (std::size_t p = 0; p < plan.passes; ++p)
    std::fill(h + p * kBuckets, h + p * kBuckets + (std::size_t{1} << plan.bits[p]), 0u);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t p = 0; p < plan.passes; ++p) ++h[p * kBuckets + digit(keys[i], plan, p)];
}

/// Sorts keys[0, n) ascending (radix passes between keys and scratch); returns where the sorted keys are.
std::uint64_t* radix_sort(std::uint64_t* keys, std::uint64_t* scratch, std::size_t n, const Executor* executor,
                          OrderingWorkspace& ws) {
  const bool parallel = executor != nullptr;
  // Serial: one read of the keys counts the digits of all passes. Parallel: a chunk holds other keys after each
  // pass, so each pass counts its own digit per chunk on the current order.
  const RadixPlan& plan = n >= kLargeFrom ? kLargePlan : kSmallPlan;
  const std::size_t chunks = parallel ? static_cast<std::size_t>(executor->threads()) * 4 : 1;
  const std::size_t chunk_len = (n + chunks - 1) / chunks;
  ws.counts.resize(chunks * kMaxPasses * kBuckets);
  ws.offsets.resize(chunks * kBuckets);
  std::uint32_t* hist = ws.counts.data();
  std::uint32_t* offsets = ws.offsets.data();
  std::uint64_t* src = keys;
  std::uint64_t* dst = scratch;
  if (!parallel) histograms(src, n, plan, hist);
  for (std::size_t pass = 0; pass < plan.passes; ++pass) {
    if (parallel) {
      executor->for_blocks(chunks, 1, [&](std::size_t c0, std::size_t c1) {
        for (std::size_t c = c0; c < c1; ++c) {
          std::uint32_t* h = hist + (c * kMaxPasses + pass) * kBuckets;
          std::fill(h, h + (std::size_t{1} << plan.bits[pass]), 0u);
          const std::size_t b = std::min(n, c * chunk_len), e = std::min(n, (c + 1) * chunk_len);
          for (std::size_t i = b; i < e; ++i) ++h[digit(src[i], plan, pass)];
        }
      });
    }
    // Exclusive prefix over (bucket, chunk) gives each chunk its write offsets; skip a pass that moves nothing.
    std::uint32_t offset = 0;
    bool single_bucket = false;
    const std::size_t pass_buckets = std::size_t{1} << plan.bits[pass];
    for (std::size_t k = 0; k < pass_buckets; ++k) {
      std::uint32_t bucket_total = 0;
      for (std::size_t c = 0; c < chunks; ++c) {
        const std::uint32_t cnt = hist[(c * kMaxPasses + pass) * kBuckets + k];
        offsets[c * kBuckets + k] = offset;
        offset += cnt;
        bucket_total += cnt;
      }
      if (bucket_total == n) single_bucket = true;
    }
    if (single_bucket) continue;
    auto scatter = [&](std::size_t c0, std::size_t c1) {
      for (std::size_t c = c0; c < c1; ++c) {
        std::uint32_t* off = offsets + c * kBuckets;
        const std::size_t b = std::min(n, c * chunk_len), e = std::min(n, (c + 1) * chunk_len);
        for (std::size_t i = b; i < e; ++i) dst[off[digit(src[i], plan, pass)]++] = src[i];
      }
    };
    if (parallel) executor->for_blocks(chunks, 1, scatter);
    else scatter(0, chunks);
    std::swap(src, dst);
  }
  return src;
}

/// Slots out of the sorted keys [begin, n) into order[begin, n); runs of equal float keys get the exact double order
/// (runs are short).
void slots_in_exact_order(const soa::TrajectoryBatch& batch, const std::uint64_t* sorted, std::size_t n,
                          std::vector<std::uint32_t>& order, std::size_t begin = 0) {
  const ExactLess less{batch};
  std::size_t i = begin;
  while (i < n) {
    const std::uint64_t key = sorted[i] >> 32;
    std::size_t j = i;
    while (j < n && (sorted[j] >> 32) == key) {
      order[j] = static_cast<std::uint32_t>(sorted[j]);
      ++j;
    }
    // Runs are usually short, but one key can be shared by many (every trajectory the collision screen proved
    // colliding has cost +inf): a run already in order, as the stable radix passes leave equal costs, is kept.
    const auto first = order.begin() + static_cast<std::ptrdiff_t>(i), last = order.begin() + static_cast<std::ptrdiff_t>(j);
    if (j - i > 1 && !std::is_sorted(first, last, less)) std::sort(first, last, less);
    i = j;
  }
}

/// The sort keys of every real slot, in slot order, into ws.keys (and ws.scratch sized for the radix passes).
void make_keys(const soa::TrajectoryBatch& batch, OrderingWorkspace& ws, bool parallel, const Executor* executor) {
  const std::size_t n = batch.trajectory_count;
  ws.keys.resize(n);
  ws.scratch.resize(n);

  // Keys in slot order, group by group (a group's real slots are contiguous and the groups are in slot order, so
  // a group's keys start at the running count of real slots before it).
  const std::size_t groups = batch.group_size();
  ws.first_key.resize(groups + 1);
  std::uint32_t* first_key = ws.first_key.data();
  first_key[0] = 0;
  for (std::size_t g = 0; g < groups; ++g) first_key[g + 1] = first_key[g] + batch.group_count[g];
  if (first_key[groups] != n) throw InvalidInput("order_trajectories: trajectory_count does not match the groups");
  auto make_keys = [&](std::size_t g0, std::size_t g1) {
    for (std::size_t g = g0; g < g1; ++g) {
      const std::size_t begin = batch.group_slot_begin[g];
      std::uint64_t* out = ws.keys.data() + first_key[g];
      for (std::uint32_t j = 0; j < batch.group_count[g]; ++j) {
        const std::size_t s = begin + j;
        out[j] = (std::uint64_t{order_key(batch.feasible[s] != 0, batch.total_cost[s])} << 32) | s;
      }
    }
  };
  if (parallel) executor->for_blocks(groups, 64, make_keys);
  else make_keys(0, groups);
}

/// The high 32 bits (the float key) t of the k-th smallest of keys[0, m) (1 <= k <= m): fewer than k keys have
/// a high part below t, at least k at most t. Radix selection over the digits 11 / 11 / 10 from the top: each
/// pass counts the digit of the keys that share the digits chosen so far (the first pass reads every key; the
/// keys of the chosen top bucket go to `candidates`, usually a small share).
std::uint32_t kth_high_key(const std::uint64_t* keys, std::size_t m, std::size_t k, std::vector<std::uint64_t>& candidates,
                           std::vector<std::uint32_t>& counts) {
  counts.assign(kBuckets, 0u);
  for (std::size_t i = 0; i < m; ++i) ++counts[keys[i] >> 53];
  auto choose = [&] {  // the bucket holding the k-th; k becomes its rank inside it
    std::size_t b = 0;
    while (k > counts[b]) k -= counts[b++];
    return static_cast<std::uint32_t>(b);
  };
  const std::uint32_t top = choose();
  candidates.clear();
  for (std::size_t i = 0; i < m; ++i)
    if ((keys[i] >> 53) == top) candidates.push_back(keys[i]);
  std::fill(counts.begin(), counts.end(), 0u);
  for (const std::uint64_t key : candidates) ++counts[(key >> 42) & 0x7FF];
  const std::uint32_t middle = choose();
  std::fill(counts.begin(), counts.end(), 0u);
  for (const std::uint64_t key : candidates)
    if (((key >> 42) & 0x7FF) == middle) ++counts[(key >> 32) & 0x3FF];
  const std::uint32_t low = choose();
  return top << 21 | middle << 10 | low;
}

/// Sorts keys [begin, n) far enough that [begin, end) holds the smallest ones in order, end >= min(begin + k, n)
/// and no key past end has the float cost key of the last one in the prefix (whole runs); writes their slots
/// (the prefix in exact order) to order. Returns end. Keys with the same float key stay in slot order in
/// [begin, n) from one call to the next (make_keys writes them so, and every move here is stable), so the radix
/// passes, which keep the order of equal digits, sort the prefix as the full sort would.
std::size_t sort_prefix(const soa::TrajectoryBatch& batch, OrderingWorkspace& ws, std::vector<std::uint32_t>& order,
                        std::size_t begin, std::size_t k) {
  const std::size_t n = batch.trajectory_count;
  std::uint64_t* keys = ws.keys.data();
  std::size_t end = n;
  k = std::max<std::size_t>(k, 1);
  if (k < n - begin) {
    // Every key whose float key is at most the k-th's: a stable partition (the others to scratch, then behind).
    const std::uint32_t t = kth_high_key(keys + begin, n - begin, k, ws.candidates, ws.counts);
    std::uint64_t* rest = ws.scratch.data();
    std::size_t front = begin, behind = 0;
    for (std::size_t i = begin; i < n; ++i) {
      const std::uint64_t key = keys[i];
      if ((key >> 32) <= t) keys[front++] = key;
      else rest[behind++] = key;
    }
    std::copy(rest, rest + behind, keys + front);
    end = front;
    for (std::size_t j = end; j < n; ++j) order[j] = static_cast<std::uint32_t>(keys[j]);
  }
  const std::size_t count = end - begin;
  if (count < kComparisonSortBelow) {
    std::sort(keys + begin, keys + end);
  } else {
    const std::uint64_t* sorted = radix_sort(keys + begin, ws.scratch.data(), count, nullptr, ws);
    if (sorted != keys + begin) std::copy(sorted, sorted + count, keys + begin);
  }
  slots_in_exact_order(batch, keys, end, order, begin);
  return end;
}

}  // namespace

std::size_t order_first(const soa::TrajectoryBatch& batch, std::vector<std::uint32_t>& order, std::size_t k,
                        const Executor* executor, OrderingWorkspace* workspace) {
  OrderingWorkspace local;
  OrderingWorkspace& ws = workspace ? *workspace : local;
  const std::size_t n = batch.trajectory_count;
  if (k >= n) {  // all of it: the full sort's radix passes are faster than a comparison sort
    order_trajectories(batch, order, executor, &ws);
    return n;
  }
  make_keys(batch, ws, executor != nullptr && executor->threads() > 1 && n >= kParallelThreshold, executor);
  order.resize(n);
  return sort_prefix(batch, ws, order, 0, k);
}

std::size_t order_more(const soa::TrajectoryBatch& batch, std::vector<std::uint32_t>& order, std::size_t sorted,
                       std::size_t k, OrderingWorkspace& ws) {
  const std::size_t n = batch.trajectory_count;
  if (ws.keys.size() != n || order.size() != n || sorted > n)
    throw InvalidInput("order_more: the workspace or order is not the one of order_first on this batch");
  return sorted == n ? n : sort_prefix(batch, ws, order, sorted, k);
}

void order_trajectories(const soa::TrajectoryBatch& batch, std::vector<std::uint32_t>& order,
                        const Executor* executor, OrderingWorkspace* workspace) {
  OrderingWorkspace local;
  OrderingWorkspace& ws = workspace ? *workspace : local;
  const std::size_t n = batch.trajectory_count;
  const bool parallel = executor != nullptr && executor->threads() > 1 && n >= kParallelThreshold;
  make_keys(batch, ws, parallel, executor);
  order.resize(n);

  // Keys are unique (the slot is in them), so a comparison sort gives the radix passes' order.
  std::uint64_t* sorted = ws.keys.data();
  if (n < kComparisonSortBelow) std::sort(sorted, sorted + n);
  else sorted = radix_sort(sorted, ws.scratch.data(), n, parallel ? executor : nullptr, ws);
  slots_in_exact_order(batch, sorted, n, order);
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
