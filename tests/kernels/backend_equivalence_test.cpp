// Every backend (scalar float, AVX2 and AVX-512 in float and double) and every thread count against the scalar
// double reference, on the reference workload and on variants that exercise the other code paths.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "fastfrenet/kernels/ordering.hpp"
#include "fastfrenet/workload/reference_workload.hpp"
#include "test_support.hpp"

namespace ff = fastfrenet;

namespace {

using Variant = ff::test::WorkloadVariant;

void expect_identical(const ff::soa::TrajectoryBatch& a, const ff::soa::TrajectoryBatch& b) {
  for (std::size_t k = 0; k < ff::soa::kNumChecks; ++k) EXPECT_TRUE(a.first_violation[k] == b.first_violation[k]);
  for (std::size_t k = 0; k < ff::soa::kNumCostTerms; ++k) EXPECT_TRUE(a.cost[k] == b.cost[k]);
  EXPECT_TRUE(a.total_cost == b.total_cost);
  EXPECT_TRUE(a.feasible == b.feasible);
}

class BackendEquivalence : public ::testing::TestWithParam<Variant> {};

TEST_P(BackendEquivalence, AgreesWithTheScalarDoubleReference) {
  const auto w = ff::planner::reference_workload();
  const Variant v = GetParam();
  ff::soa::TrajectoryBatch ref = ff::test::make_variant_batch(w, v);
  ff::kernels::evaluate(ref, w.path.view(), w.evaluation, ff::test::kReference);
  std::size_t feasible = 0;
  for (std::size_t s = 0; s < ref.slot_size(); ++s) feasible += !ref.is_padding(s) && ref.feasible[s];
  ASSERT_GT(feasible, 0u) << "the workload should have feasible trajectories";
  ASSERT_LT(feasible, ref.trajectory_count) << "and infeasible ones";
  std::vector<std::uint32_t> ref_order;
  ff::kernels::order_trajectories(ref, ref_order);

  const ff::kernels::Executor two(2);
  for (const auto& backend : ff::test::supported_backends()) {
    const bool f32 = backend.precision == ff::kernels::Precision::float32;
    SCOPED_TRACE(std::string(ff::kernels::isa_name(backend.isa)) + " " +
                 std::string(ff::kernels::precision_name(backend.precision)));
    ff::soa::TrajectoryBatch b = ff::test::make_variant_batch(w, v);
    ff::kernels::evaluate(b, w.path.view(), w.evaluation, backend);
    // Costs: relative agreement (double: rounding only; float: measured below 1e-5 on these workloads).
    const double tol = f32 ? 1e-4 : 1e-9;
    std::size_t verdict_mismatches = 0;
    for (std::size_t s = 0; s < b.slot_size(); ++s) {
      if (b.is_padding(s)) continue;
      for (std::size_t k = 0; k < ff::soa::kNumChecks; ++k)
        verdict_mismatches += b.first_violation[k][s] != ref.first_violation[k][s];
      if (!ref.feasible[s] || !b.feasible[s]) continue;  // costs of infeasible ones may be wild (v ~ 0.001)
      for (std::size_t k = 0; k < ff::soa::kNumKernelCostTerms; ++k) {
        // Per-term values are stored as float (the total is double): float rounding is the floor here.
        const double r = ref.cost[k][s];
        ASSERT_NEAR(b.cost[k][s], r, std::max(tol, 2e-7) * std::max(1.0, std::abs(r)))
            << "slot " << s << " term " << ff::soa::cost_term_name(static_cast<ff::soa::CostTerm>(k));
      }
    }
    if (f32) {
      // Float may flip a verdict only where the reference is within float rounding of a limit: rare.
      EXPECT_LE(verdict_mismatches, ref.trajectory_count / 500) << verdict_mismatches << " verdict mismatches";
    } else {
      EXPECT_EQ(verdict_mismatches, 0u);
    }
    // The optimal trajectory (first of the order) is the same one, or as good within float tolerance.
    std::vector<std::uint32_t> order;
    ff::kernels::order_trajectories(b, order);
    ASSERT_EQ(order.size(), ref_order.size());
    // Same order of the feasible trajectories up to ties: position by position the reference costs agree.
    const double order_tol = f32 ? 1e-3 : 1e-9;
    for (std::size_t i = 0; i < feasible; ++i) {
      ASSERT_EQ(ref.feasible[order[i]], 1) << "position " << i;
      ASSERT_NEAR(ref.total_cost[order[i]], ref.total_cost[ref_order[i]],
                  order_tol * std::max(1.0, ref.total_cost[ref_order[i]]))
          << "position " << i;
      if (f32) break;  // float: the optimal trajectory is as good; deeper positions may swap near-ties
    }
    // Two threads give bit-identical results.
    ff::soa::TrajectoryBatch t = ff::test::make_variant_batch(w, v);
    ff::kernels::evaluate(t, w.path.view(), w.evaluation, backend, &two);
    expect_identical(b, t);
  }
}

INSTANTIATE_TEST_SUITE_P(Workloads, BackendEquivalence,
                         ::testing::Values(Variant{"reference_level0", 0, 10.0, 0.2, false},
                                           Variant{"reference_level1", 1, 10.0, 0.2, false},
                                           Variant{"reference_level2", 2, 10.0, 0.2, false},
                                           Variant{"reference_level4", 4, 10.0, 0.2, false},
                                           Variant{"low_velocity_mode", 2, 1.0, 0.2, false},
                                           Variant{"fast_off_centre", 3, 25.0, -1.3, false},
                                           Variant{"position_sampling", 2, 10.0, 0.2, true}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(BackendEquivalence, TwinVectorsGiveBitIdenticalResults) {
  // Where a group fills two vectors, the kernel runs them as one lane type of twice the width (Twin, AVX2 float):
  // the same instructions on the same values, so every slot's results must be those of one vector at a time, bit
  // for bit, on every backend (the others ignore the setting), with a remainder vector (levels 3 and 4: 18 and 34
  // trajectories per group), in arc-length mode and position-sampled.
  const auto w = ff::planner::reference_workload();
  const Variant variants[] = {{"level2", 2, 10.0, 0.2, false},
                              {"level3", 3, 10.0, 0.2, false},
                              {"level4_fast_off_centre", 4, 25.0, -1.3, false},
                              {"level3_low_velocity", 3, 1.0, 0.2, false},
                              {"level2_position", 2, 10.0, 0.2, true}};
  for (const auto& backend : ff::test::supported_backends()) {
    for (const Variant& v : variants) {
      SCOPED_TRACE(std::string(ff::kernels::isa_name(backend.isa)) + " " +
                   std::string(ff::kernels::precision_name(backend.precision)) + " " + v.name);
      ff::kernels::EvaluationSettings one_at_a_time = w.evaluation;
      one_at_a_time.twin_vectors = false;
      ff::soa::TrajectoryBatch twin = ff::test::make_variant_batch(w, v), single = twin;
      ff::kernels::evaluate(twin, w.path.view(), w.evaluation, backend);
      ff::kernels::evaluate(single, w.path.view(), one_at_a_time, backend);
      for (std::size_t k = 0; k < ff::soa::kNumChecks; ++k) EXPECT_TRUE(twin.first_violation[k] == single.first_violation[k]);
      for (std::size_t k = 0; k < ff::soa::kNumKernelCostTerms; ++k)
        EXPECT_EQ(0, std::memcmp(twin.cost[k].data(), single.cost[k].data(), sizeof(float) * single.cost[k].size()));
      EXPECT_EQ(0, std::memcmp(twin.total_cost.data(), single.total_cost.data(), sizeof(double) * single.total_cost.size()));
      EXPECT_TRUE(twin.feasible == single.feasible);
    }
  }
}

TEST(BackendEquivalence, SmallGroupsSharingVectorsGiveBitIdenticalResults) {
  // Groups of at most half a vector (level 0: 4 trajectories; level 1 on AVX-512 float: 6) share one vector of
  // lanes with a neighbour of the same t1, four of at most a quarter of a 16-lane vector (level 0 on AVX-512 float)
  // with three (PackedGroups). Every slot's results, padding included, must be those of one group per vector, on
  // every backend, for time-mode, arc-length-mode and position-sampled batches and with the groups split over two
  // threads.
  const auto w = ff::planner::reference_workload();
  const Variant variants[] = {{"level0", 0, 10.0, 0.2, false},        {"level1", 1, 10.0, 0.2, false},
                              {"level0_low_velocity", 0, 1.0, 0.2, false}, {"level0_position", 0, 10.0, 0.2, true},
                              {"level0_fast_off_centre", 0, 25.0, -1.3, false}};
  const ff::kernels::Executor two(2);
  for (const auto& backend : ff::test::supported_backends()) {
    for (const Variant& v : variants) {
      for (const ff::kernels::Executor* executor : {static_cast<const ff::kernels::Executor*>(nullptr), &two}) {
        SCOPED_TRACE(std::string(ff::kernels::isa_name(backend.isa)) + " " +
                     std::string(ff::kernels::precision_name(backend.precision)) + " " + v.name +
                     (executor ? " 2 threads" : " 1 thread"));
        ff::kernels::EvaluationSettings one_per_vector = w.evaluation;
        one_per_vector.pair_small_groups = false;
        ff::soa::TrajectoryBatch paired = ff::test::make_variant_batch(w, v), single = paired;
        ff::kernels::evaluate(paired, w.path.view(), w.evaluation, backend, executor);
        ff::kernels::evaluate(single, w.path.view(), one_per_vector, backend, executor);
        // Bit for bit (a NaN total is a result too: == would call two equal NaNs different), but see the totals.
        for (std::size_t k = 0; k < ff::soa::kNumChecks; ++k)
          EXPECT_TRUE(paired.first_violation[k] == single.first_violation[k]);
        for (std::size_t k = 0; k < ff::soa::kNumCostTerms; ++k) {  // per-term values are stored as float
          ASSERT_EQ(paired.cost[k].size(), single.cost[k].size());
          if (!single.cost[k].empty())  // the obstacle terms' columns are empty before the obstacle stage
            EXPECT_EQ(0, std::memcmp(paired.cost[k].data(), single.cost[k].data(), sizeof(float) * single.cost[k].size()));
        }
        // Float: bit for bit. Double: the group tables' scalar double arithmetic is contracted into FMAs where
        // GCC inlines it, which differs between the two loops, so the last bits may (1e-15 relative, measured).
        const bool f64 = backend.precision == ff::kernels::Precision::float64;
        const auto same = [&](double x, double y) {
          if (!f64 || std::isnan(x) || std::isnan(y)) return std::memcmp(&x, &y, sizeof(double)) == 0;
          return std::abs(x - y) <= 1e-13 * std::max(1.0, std::abs(y));
        };
        for (std::size_t slot = 0, shown = 0; slot < single.slot_size() && shown < 3; ++slot)
          if (!same(paired.total_cost[slot], single.total_cost[slot])) {
            ADD_FAILURE() << "total cost of slot " << slot << (single.is_padding(slot) ? " (padding)" : "") << ": "
                          << paired.total_cost[slot] << " vs " << single.total_cost[slot];
            ++shown;
          }
        EXPECT_TRUE(paired.feasible == single.feasible);
      }
    }
  }
}

TEST(BackendEquivalence, PointStatesOfSimdBackendsMatchTheReference) {
  const auto w = ff::planner::reference_workload();
  ff::soa::TrajectoryBatch b = ff::test::make_variant_batch(w, {"", 2, 10.0, 0.2, false});
  ff::kernels::evaluate(b, w.path.view(), w.evaluation, ff::test::kReference);
  // Feasible trajectories: on infeasible ones near standstill (v1 = 0.001) float cannot resolve d_ss = d''/s'^2.
  std::vector<std::uint32_t> slots;
  for (std::uint32_t s = 0; s < b.slot_size(); s += 7)
    if (!b.is_padding(s) && b.feasible[s]) slots.push_back(s);
  ASSERT_GT(slots.size(), 20u);
  ff::soa::PointStates ref;
  ff::kernels::evaluate_states(b, slots, w.path.view(), w.evaluation, ff::test::kReference, ref);
  for (const auto& backend : ff::test::supported_backends()) {
    const bool f32 = backend.precision == ff::kernels::Precision::float32;
    ff::soa::PointStates ps;
    ff::kernels::evaluate_states(b, slots, w.path.view(), w.evaluation, backend, ps);
    for (std::size_t q = 0; q < ff::soa::kNumPointQuantities; ++q) {
      const auto quantity = static_cast<ff::soa::PointQuantity>(q);
      for (std::size_t k = 0; k < slots.size(); ++k)
        for (std::size_t i = 0; i < ps.points(); ++i) {
          const double r = ref.value(quantity, k, i);
          // float: x, y ~ 100 m carry ~1e-5 m; the rest ~1e-5 relative.
          const double tol = f32 ? 5e-4 * std::max(1.0, std::abs(r)) : 1e-9 * std::max(1.0, std::abs(r));
          ASSERT_NEAR(ps.value(quantity, k, i), r, tol)
              << ff::soa::point_quantity_name(quantity) << " slot " << slots[k] << " point " << i << " backend "
              << ff::kernels::isa_name(backend.isa) << " " << ff::kernels::precision_name(backend.precision);
        }
    }
  }
}

TEST(BackendEquivalence, EvaluateStatesAgreesWithEvaluate) {
  // The verdicts and costs that evaluate_states rewrites are those of evaluate, and the kept states reproduce them.
  const auto w = ff::planner::reference_workload();
  ff::soa::TrajectoryBatch b = ff::test::make_variant_batch(w, {"", 1, 10.0, 0.2, false});
  ff::kernels::evaluate(b, w.path.view(), w.evaluation, ff::test::kReference);
  const ff::soa::TrajectoryBatch before = b;
  std::vector<std::uint32_t> slots{0, 1, 17};
  ff::soa::PointStates ps;
  ff::kernels::evaluate_states(b, slots, w.path.view(), w.evaluation, ff::test::kReference, ps);
  expect_identical(before, b);
  for (std::size_t k = 0; k < slots.size(); ++k) {
    // distance-to-reference term = trapezoid integral of d^2 of the kept states
    double integral = 0.0;
    const double dt = w.evaluation.grid.dt;
    for (std::size_t i = 0; i < ps.points(); ++i) {
      const double d = ps.value(ff::soa::PointQuantity::d, k, i);
      integral += (i == 0 || i + 1 == ps.points() ? 0.5 : 1.0) * dt * d * d;
    }
    EXPECT_NEAR(b.cost[static_cast<std::size_t>(ff::soa::CostTerm::distance_to_reference)][slots[k]], integral,
                2e-7 * std::max(1.0, integral));  // stored as float
  }
}

TEST(BackendEquivalence, DistanceTermMeasuresFromTheDesiredOffset) {
  // With desired_offset c the distance-to-reference term is the trapezoid integral of (d - c)^2 of the kept states,
  // on every backend; nothing else changes.
  const auto w = ff::planner::reference_workload();
  auto settings = w.evaluation;
  settings.weights.desired_offset = 0.7;
  const std::vector<std::uint32_t> slots{0, 1, 3, 17};
  const auto term = static_cast<std::size_t>(ff::soa::CostTerm::distance_to_reference);
  for (const ff::kernels::Backend backend : ff::test::supported_backends()) {
    ff::soa::TrajectoryBatch plain = ff::test::make_variant_batch(w, {"", 1, 10.0, 0.2, false});
    ff::soa::TrajectoryBatch shifted = plain;
    ff::kernels::evaluate(plain, w.path.view(), w.evaluation, backend);
    ff::kernels::evaluate(shifted, w.path.view(), settings, backend);
    ff::soa::PointStates ps;
    ff::kernels::evaluate_states(shifted, slots, w.path.view(), settings, backend, ps);
    for (std::size_t k = 0; k < slots.size(); ++k) {
      double integral = 0.0;
      const double dt = settings.grid.dt;
      for (std::size_t i = 0; i < ps.points(); ++i) {
        const double e = ps.value(ff::soa::PointQuantity::d, k, i) - 0.7;
        integral += (i == 0 || i + 1 == ps.points() ? 0.5 : 1.0) * dt * e * e;
      }
      EXPECT_NEAR(shifted.cost[term][slots[k]], integral, 2e-5 * std::max(1.0, integral))
          << ff::kernels::isa_name(backend.isa) << " " << ff::kernels::precision_name(backend.precision);
      EXPECT_NE(shifted.cost[term][slots[k]], plain.cost[term][slots[k]]);
      for (std::size_t c = 0; c < ff::soa::kNumChecks; ++c) EXPECT_EQ(shifted.first_violation[c][slots[k]], plain.first_violation[c][slots[k]]);
    }
  }
}

TEST(BackendEquivalence, VelocityOffsetTermInBothForms) {
  // The velocity-offset term against its definition on the kept velocities, on every backend: FastFrenet's
  // trapezoid integral of |v - v_des| plus the end term, and the frenetix 0.1.3 core's form (the L2 norm of
  // v - v_des over the last floor(points / 2) points plus the end term); nothing else changes.
  const auto w = ff::planner::reference_workload();
  auto integral_settings = w.evaluation;
  integral_settings.weights.desired_velocity = 9.0;
  auto tail_settings = integral_settings;
  tail_settings.weights.velocity_offset_form = ff::kernels::VelocityOffsetForm::frenetix_tail_norm;
  const std::vector<std::uint32_t> slots{0, 1, 3, 17};
  const auto term = static_cast<std::size_t>(ff::soa::CostTerm::velocity_offset);
  for (const ff::kernels::Backend backend : ff::test::supported_backends()) {
    ff::soa::TrajectoryBatch integral = ff::test::make_variant_batch(w, {"", 1, 10.0, 0.2, false});
    ff::soa::TrajectoryBatch tail = integral;
    ff::kernels::evaluate(integral, w.path.view(), integral_settings, backend);
    ff::kernels::evaluate(tail, w.path.view(), tail_settings, backend);
    ff::soa::PointStates ps;
    ff::kernels::evaluate_states(tail, slots, w.path.view(), tail_settings, backend, ps);
    const std::size_t n = ps.points();
    for (std::size_t k = 0; k < slots.size(); ++k) {
      double trapezoid = 0.0, squares = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const double e = ps.value(ff::soa::PointQuantity::velocity, k, i) - 9.0;
        trapezoid += (i == 0 || i + 1 == n ? 0.5 : 1.0) * w.evaluation.grid.dt * std::abs(e);
        if (i >= n - n / 2) squares += e * e;
      }
      const double end = ps.value(ff::soa::PointQuantity::velocity, k, n - 1) - 9.0;
      const std::string where = std::string(ff::kernels::isa_name(backend.isa)) + " " +
                                std::string(ff::kernels::precision_name(backend.precision));
      EXPECT_NEAR(integral.cost[term][slots[k]], trapezoid + end * end, 2e-5 * std::max(1.0, trapezoid)) << where;
      EXPECT_NEAR(tail.cost[term][slots[k]], std::sqrt(squares) + end * end, 2e-5 * std::max(1.0, squares)) << where;
      for (std::size_t c = 0; c < ff::soa::kNumChecks; ++c)
        EXPECT_EQ(tail.first_violation[c][slots[k]], integral.first_violation[c][slots[k]]);
    }
  }
}

}  // namespace

namespace {

// Which backends the "every backend" tests of this run covered, and why any was left out: skipped (and so named in
// ctest's summary) when one was, so an AVX2-only machine does not pass them silently without the AVX-512 code.
TEST(BackendCoverage, EveryIsaOfTheBuildRanOnThisCpu) {
  namespace k = fastfrenet::kernels;
  std::string ran, left_out;
  for (const k::Isa isa : {k::Isa::scalar, k::Isa::avx2, k::Isa::avx512}) {
    const std::string name(k::isa_name(isa));
    if (k::isa_supported(isa)) {
      ran += (ran.empty() ? "" : ", ") + name;
      continue;
    }
    bool cpu = true;
#if defined(__x86_64__) || defined(__i386__)
    if (isa == k::Isa::avx2) cpu = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    if (isa == k::Isa::avx512) cpu = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw");
#endif
    left_out += (left_out.empty() ? "" : ", ") + name +
                (cpu ? (std::getenv("FASTFRENET_ISA") ? " (capped by FASTFRENET_ISA)" : " (not compiled)")
                     : " (this CPU lacks it)");
  }
  std::printf("backends that ran: %s; left out: %s\n", ran.c_str(), left_out.empty() ? "none" : left_out.c_str());
  if (!left_out.empty()) GTEST_SKIP() << "left out: " << left_out << " (ran: " << ran << ")";
}

}  // namespace
