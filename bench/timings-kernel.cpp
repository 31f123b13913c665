// Google Benchmark timings of the trajectory kernel on the reference workload (docs/benchmarks.md).
// Arguments: level (0..5), precision (0 = float, 1 = double), threads (0 = all cores).
// Counters: ns per trajectory (total) and the trajectory count. Run with --benchmark_repetitions=N for medians.

#include <benchmark/benchmark.h>

#include <vector>

#include "fastfrenet/kernels/evaluate.hpp"
#include "fastfrenet/kernels/ordering.hpp"
#include "fastfrenet/workload/reference_workload.hpp"

namespace ff = fastfrenet;

namespace {

const ff::planner::ReferenceWorkload& workload() {
  static const ff::planner::ReferenceWorkload w = ff::planner::reference_workload();
  return w;
}

ff::kernels::Backend backend_of(const benchmark::State& state) {
  return {state.range(1) == 0 ? ff::kernels::Precision::float32 : ff::kernels::Precision::float64,
          ff::kernels::best_isa()};
}

/// The batch of the state's level, sampled and (if `evaluated`) evaluated once, outside the timing.
ff::soa::TrajectoryBatch prepared_batch(const benchmark::State& state, const ff::kernels::Executor& ex,
                                        bool evaluated) {
  const auto& w = workload();
  ff::soa::TrajectoryBatch batch;
  ff::planner::fill_batch(ff::planner::reference_grid(static_cast<int>(state.range(0)), w.state, w.sampling), w.state,
                          w.sampling, batch);
  if (evaluated) ff::kernels::evaluate(batch, w.path.view(), w.evaluation, backend_of(state), &ex);
  return batch;
}

void set_counters(benchmark::State& state, std::size_t trajectories, const ff::kernels::Executor& ex) {
  state.counters["trajectories"] = static_cast<double>(trajectories);
  state.counters["threads"] = ex.threads();
  state.counters["ns_per_traj"] = benchmark::Counter(static_cast<double>(trajectories),
                                                     benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}

/// The whole reference cycle: sample (grid + coefficients) + evaluate + order.
void BM_ReferenceCycle(benchmark::State& state) {
  const auto& w = workload();
  const ff::kernels::Executor ex(static_cast<int>(state.range(2)));
  const auto backend = backend_of(state);
  ff::soa::TrajectoryBatch batch;
  ff::kernels::OrderingWorkspace ws;
  std::vector<std::uint32_t> order;
  for (auto _ : state) {
    ff::planner::fill_batch(ff::planner::reference_grid(static_cast<int>(state.range(0)), w.state, w.sampling),
                            w.state, w.sampling, batch);
    ff::kernels::evaluate(batch, w.path.view(), w.evaluation, backend, &ex);
    ff::kernels::order_trajectories(batch, order, &ex, &ws);
    benchmark::DoNotOptimize(order.data());
  }
  set_counters(state, batch.trajectory_count, ex);
}

void BM_Sample(benchmark::State& state) {
  const auto& w = workload();
  const ff::kernels::Executor ex(1);
  ff::soa::TrajectoryBatch batch;
  for (auto _ : state) {
    ff::planner::fill_batch(ff::planner::reference_grid(static_cast<int>(state.range(0)), w.state, w.sampling),
                            w.state, w.sampling, batch);
    benchmark::DoNotOptimize(batch.lat[2].data());
  }
  set_counters(state, batch.trajectory_count, ex);
}

void BM_Evaluate(benchmark::State& state) {
  const auto& w = workload();
  const ff::kernels::Executor ex(static_cast<int>(state.range(2)));
  const auto backend = backend_of(state);
  ff::soa::TrajectoryBatch batch = prepared_batch(state, ex, false);
  for (auto _ : state) {
    ff::kernels::evaluate(batch, w.path.view(), w.evaluation, backend, &ex);
    benchmark::DoNotOptimize(batch.total_cost.data());
  }
  set_counters(state, batch.trajectory_count, ex);
}

void BM_Order(benchmark::State& state) {
  const ff::kernels::Executor ex(static_cast<int>(state.range(2)));
  const ff::soa::TrajectoryBatch batch = prepared_batch(state, ex, true);
  ff::kernels::OrderingWorkspace ws;
  std::vector<std::uint32_t> order;
  for (auto _ : state) {
    ff::kernels::order_trajectories(batch, order, &ex, &ws);
    benchmark::DoNotOptimize(order.data());
  }
  set_counters(state, batch.trajectory_count, ex);
}

void BM_SelectBest10(benchmark::State& state) {
  const ff::kernels::Executor ex(1);
  const ff::soa::TrajectoryBatch batch = prepared_batch(state, ex, true);
  std::vector<std::uint32_t> best;
  for (auto _ : state) {
    ff::kernels::select_best(batch, 10, best);
    benchmark::DoNotOptimize(best.data());
  }
  set_counters(state, batch.trajectory_count, ex);
}

/// Per-point states of the 10 best trajectories (what the collision stage and plotting ask for).
void BM_EvaluateStates10(benchmark::State& state) {
  const auto& w = workload();
  const ff::kernels::Executor ex(1);
  ff::soa::TrajectoryBatch batch = prepared_batch(state, ex, true);
  std::vector<std::uint32_t> best;
  ff::kernels::select_best(batch, 10, best);
  ff::soa::PointStates ps;
  for (auto _ : state) {
    ff::kernels::evaluate_states(batch, best, w.path.view(), w.evaluation, backend_of(state), ps);
    benchmark::DoNotOptimize(ps.row(ff::soa::PointQuantity::x, 0).data());
  }
  state.counters["trajectories"] = 10;
}

void levels_precisions_threads(benchmark::internal::Benchmark* b) {
  for (int level = 0; level <= 5; ++level)
    for (int precision : {0, 1})
      for (int threads : {1, 0}) b->Args({level, precision, threads});
  b->ArgNames({"level", "double", "threads"})->Unit(benchmark::kMicrosecond)->UseRealTime();
}

void levels_precisions(benchmark::internal::Benchmark* b) {
  for (int level = 0; level <= 5; ++level)
    for (int precision : {0, 1}) b->Args({level, precision, 1});
  b->ArgNames({"level", "double", "threads"})->Unit(benchmark::kMicrosecond);
}

BENCHMARK(BM_ReferenceCycle)->Apply(levels_precisions_threads);
BENCHMARK(BM_Sample)->DenseRange(0, 5)->ArgName("level")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Evaluate)->Apply(levels_precisions_threads);
BENCHMARK(BM_Order)->Apply(levels_precisions_threads);
BENCHMARK(BM_SelectBest10)->Apply(levels_precisions);
BENCHMARK(BM_EvaluateStates10)->Apply(levels_precisions);

}  // namespace

BENCHMARK_MAIN();
