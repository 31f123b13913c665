#include "fastfrenet/kernels/ordering.hpp"
#include "fastfrenet/kernels/errors.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace ff = fastfrenet;

namespace {

/// A batch with random feasibility and costs (ties, NaN, +inf, values equal in float but not in double) and
/// groups of uneven size, so that padding slots exist.
ff::soa::TrajectoryBatch random_batch(std::size_t groups, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::uint32_t> lanes(1, 70);
  std::vector<std::uint32_t> layout(groups);
  for (auto& l : layout) l = lanes(rng);
  ff::soa::TrajectoryBatch b;
  b.assign_layout(layout);
  std::uniform_real_distribution<double> cost(0.0, 100.0);
  std::uint32_t k = 0;
  for (std::size_t g = 0; g < groups; ++g)
    for (std::uint32_t j = 0; j < layout[g]; ++j) {
      const std::size_t s = b.group_slot_begin[g] + j;
      b.slot_trajectory[s] = k++;
      b.feasible[s] = rng() % 3 != 0;
      const auto r = rng() % 20;
      b.total_cost[s] = r == 0 ? 42.0                                          // exact ties
                        : r == 1 ? 42.0 + 1e-12                                // equal as float, not as double
                        : r == 2 ? std::numeric_limits<double>::quiet_NaN()
                        : r == 3 ? std::numeric_limits<double>::infinity()
                                 : cost(rng);
    }
  b.trajectory_count = k;
  return b;
}

std::vector<std::uint32_t> reference_order(const ff::soa::TrajectoryBatch& b) {
  std::vector<std::uint32_t> v;
  for (std::uint32_t s = 0; s < b.slot_size(); ++s)
    if (!b.is_padding(s)) v.push_back(s);
  auto key = [&](std::uint32_t s) {
    const double c = b.total_cost[s];
    return std::tuple(b.feasible[s] ? 0 : 1, std::isnan(c) ? 2 : (std::isinf(c) ? 1 : 0), std::isnan(c) ? 0.0 : c, s);
  };
  std::sort(v.begin(), v.end(), [&](auto x, auto y) { return key(x) < key(y); });
  return v;
}

TEST(Ordering, FeasibleFirstThenExactCostThenSlot) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto b = random_batch(seed * 97, seed);
    std::vector<std::uint32_t> order;
    ff::kernels::order_trajectories(b, order);
    EXPECT_EQ(order, reference_order(b)) << "seed " << seed;
  }
}

TEST(Ordering, SmallBatchesTakeTheComparisonSortWithTheSameOrder) {
  // Below 256 keys the ordering sorts by comparison instead of radix passes: both sides of that switch.
  bool below = false, above = false;
  for (unsigned seed = 11; seed <= 40; ++seed) {
    const auto b = random_batch(1 + seed % 12, seed);
    below |= b.trajectory_count < 256, above |= b.trajectory_count >= 256;
    std::vector<std::uint32_t> order;
    ff::kernels::order_trajectories(b, order);
    EXPECT_EQ(order, reference_order(b)) << "seed " << seed << ", " << b.trajectory_count << " trajectories";
  }
  EXPECT_TRUE(below && above);
}

TEST(Ordering, OrderFirstAndMoreGiveTheFullOrdersPrefix) {
  // The lazy order of the best-first search: its sorted prefix is the full order's, whatever the steps (1 entry,
  // odd sizes, past the end); the whole order is always a permutation of the real slots. Batches with ties, NaN,
  // +inf and costs equal in float only (runs that the prefix must take whole).
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const auto b = random_batch(seed * 37, 100 + seed);
    const auto full = reference_order(b);
    std::vector<std::uint32_t> all = full;
    std::sort(all.begin(), all.end());
    for (std::size_t step : {std::size_t{1}, std::size_t{7}, std::size_t{100}, std::size_t{1000000}}) {
      SCOPED_TRACE("seed " + std::to_string(seed) + ", step " + std::to_string(step));
      ff::kernels::OrderingWorkspace ws;
      std::vector<std::uint32_t> order;
      std::size_t sorted = ff::kernels::order_first(b, order, step, nullptr, &ws), checked = 0;
      ASSERT_GE(sorted, std::min(step, full.size()));
      for (std::size_t rounds = 0; rounds <= full.size(); ++rounds) {
        // The new part of the prefix (earlier parts stay: order_more rewrites only what follows them).
        ASSERT_TRUE(std::equal(order.begin() + static_cast<std::ptrdiff_t>(checked),
                               order.begin() + static_cast<std::ptrdiff_t>(sorted), full.begin() + static_cast<std::ptrdiff_t>(checked)));
        checked = sorted;
        if (rounds % 256 == 0) {
          std::vector<std::uint32_t> perm = order;
          std::sort(perm.begin(), perm.end());
          ASSERT_EQ(perm, all);
        }
        if (sorted == full.size()) break;
        const std::size_t before = sorted;
        sorted = ff::kernels::order_more(b, order, sorted, step, ws);
        ASSERT_GE(sorted, std::min(before + step, full.size()));
      }
      EXPECT_EQ(sorted, full.size());
      EXPECT_EQ(order, full);
    }
  }
  ff::kernels::OrderingWorkspace other;
  std::vector<std::uint32_t> order;
  const auto b = random_batch(5, 3);
  EXPECT_THROW(ff::kernels::order_more(b, order, 0, 1, other), ff::InvalidInput);
}

TEST(Ordering, ParallelRadixSortGivesTheSameOrder) {
  const auto b = random_batch(2000, 7);  // ~70k trajectories: above the parallel threshold
  ASSERT_GT(b.trajectory_count, 16384u);
  const ff::kernels::Executor two(2);
  ff::kernels::OrderingWorkspace ws;
  std::vector<std::uint32_t> serial, parallel;
  ff::kernels::order_trajectories(b, serial);
  ff::kernels::order_trajectories(b, parallel, &two, &ws);
  EXPECT_EQ(serial, parallel);
  EXPECT_EQ(serial, reference_order(b));
  ff::kernels::order_trajectories(b, parallel, &two, &ws);  // reused workspace
  EXPECT_EQ(serial, parallel);
}

TEST(Ordering, SelectBestIsThePrefixOfTheFullOrder) {
  const auto b = random_batch(300, 3);
  const auto full = reference_order(b);
  for (std::size_t k : {std::size_t{0}, std::size_t{1}, std::size_t{10}, std::size_t{500}, full.size(), full.size() + 5}) {
    std::vector<std::uint32_t> best;
    ff::kernels::select_best(b, k, best);
    const std::size_t n = std::min(k, full.size());
    ASSERT_EQ(best.size(), n);
    EXPECT_TRUE(std::equal(best.begin(), best.end(), full.begin())) << "k = " << k;
  }
}

TEST(Ordering, PaddingSlotsAreNeverReported) {
  const auto b = random_batch(50, 11);
  std::vector<std::uint32_t> order;
  ff::kernels::order_trajectories(b, order);
  EXPECT_EQ(order.size(), b.trajectory_count);
  for (auto s : order) EXPECT_FALSE(b.is_padding(s));
}

}  // namespace
