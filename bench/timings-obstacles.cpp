// Google Benchmark timings of the obstacle side of a planning cycle on the reference workload's obstacle variant
// (BENCHMARK.md "3 obstacles", more placed the same way; docs/benchmarks.md): the obstacle stage with and without
// the collision screen, the screen alone, the funnel, and what a closed-loop cycle rebuilds from the predictions
// (the kernels' obstacle table and the collision checker), and the whole cycle after sampling with every stage over
// the batch or the best-first search (BM_Cycle).
// Arguments: level (0..5), obstacles K, precision (0 = float, 1 = double); one thread.

#include <benchmark/benchmark.h>

#include <vector>

#include "fastfrenet/funnel/collision.hpp"
#include "fastfrenet/funnel/funnel.hpp"
#include "fastfrenet/funnel/prediction.hpp"
#include "fastfrenet/kernels/evaluate.hpp"
#include "fastfrenet/kernels/obstacles.hpp"
#include "fastfrenet/kernels/ordering.hpp"
#include "fastfrenet/workload/reference_workload.hpp"

namespace ff = fastfrenet;

namespace {

const ff::planner::ReferenceWorkload& workload() {
  static const ff::planner::ReferenceWorkload w = ff::planner::reference_workload();
  return w;
}

/// Everything a cycle of the obstacle variant needs, built once outside the timing.
struct Scene {
  ff::kernels::Backend backend;
  std::vector<ff::planner::PredictedObstacle> predictions;
  ff::kernels::ObstacleSteps obstacles;
  ff::planner::CollisionChecker checker;
  ff::planner::RoadBoundary road;
  ff::kernels::ObstacleCostSettings cost;
  ff::soa::TrajectoryBatch batch;  ///< sampled and evaluated (no obstacle terms yet)
  std::vector<ff::kernels::ScreenVerdict> verdicts;

  explicit Scene(const benchmark::State& state)
      : backend{state.range(2) == 0 ? ff::kernels::Precision::float32 : ff::kernels::Precision::float64,
                ff::kernels::best_isa()},
        predictions(ff::planner::reference_predictions(workload(), static_cast<std::size_t>(state.range(1)))),
        obstacles(ff::planner::to_obstacle_steps(predictions, workload().evaluation.grid.points)),
        checker(ff::planner::CollisionChecker::from_predictions(predictions, workload().evaluation.grid.points)),
        road(ff::planner::RoadBoundary::from_scenario(ff::planner::reference_road(workload()))),
        cost{.ego_half_length = 0.5 * workload().vehicle.length, .ego_half_width = 0.5 * workload().vehicle.width} {
    const auto& w = workload();
    ff::planner::fill_batch(ff::planner::reference_grid(static_cast<int>(state.range(0)), w.state, w.sampling),
                            w.state, w.sampling, batch);
    ff::kernels::evaluate(batch, w.path.view(), w.evaluation, backend, nullptr);
  }
};

void set_counters(benchmark::State& state, const Scene& s) {
  state.counters["trajectories"] = static_cast<double>(s.batch.trajectory_count);
  state.counters["ns_per_traj"] = benchmark::Counter(static_cast<double>(s.batch.trajectory_count),
                                                     benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}

/// The obstacle stage as the planner runs it: cost terms and the collision screen in one pass.
void BM_ObstacleStage(benchmark::State& state) {
  const auto& w = workload();
  Scene s(state);
  for (auto _ : state) {
    ff::kernels::evaluate_obstacle_costs(s.batch, w.path.view(), w.evaluation, s.obstacles, s.cost, s.backend, nullptr,
                                         &s.checker.screen_disks(), &s.verdicts);
    benchmark::DoNotOptimize(s.batch.total_cost.data());
  }
  set_counters(state, s);
}

/// The cost terms alone (no screen: no vector is skipped as proven colliding).
void BM_ObstacleTerms(benchmark::State& state) {
  const auto& w = workload();
  Scene s(state);
  for (auto _ : state) {
    ff::kernels::evaluate_obstacle_costs(s.batch, w.path.view(), w.evaluation, s.obstacles, s.cost, s.backend);
    benchmark::DoNotOptimize(s.batch.total_cost.data());
  }
  set_counters(state, s);
}

/// The collision screen alone.
void BM_Screen(benchmark::State& state) {
  const auto& w = workload();
  Scene s(state);
  for (auto _ : state) {
    ff::kernels::screen_collisions(s.batch, w.path.view(), w.evaluation, s.checker.screen_disks(), s.cost.ego_half_length,
                                   s.cost.ego_half_width, s.backend, s.verdicts);
    benchmark::DoNotOptimize(s.verdicts.data());
  }
  set_counters(state, s);
}

/// Ordering and the funnel to the first valid candidate, after the obstacle stage.
void BM_Funnel(benchmark::State& state) {
  const auto& w = workload();
  Scene s(state);
  ff::kernels::evaluate_obstacle_costs(s.batch, w.path.view(), w.evaluation, s.obstacles, s.cost, s.backend, nullptr,
                                       &s.checker.screen_disks(), &s.verdicts);
  std::vector<std::uint32_t> order;
  ff::kernels::order_trajectories(s.batch, order);
  const ff::planner::FunnelWorld world{&s.checker, &s.road, &s.obstacles, &s.predictions, &s.verdicts};
  ff::planner::FunnelSettings fs;
  fs.ego_half_length = s.cost.ego_half_length, fs.ego_half_width = s.cost.ego_half_width;
  for (auto _ : state) {
    const auto result = ff::planner::run_funnel(s.batch, order, w.path.view(), w.evaluation, s.backend, world, fs);
    benchmark::DoNotOptimize(result.stats.checked);
  }
  set_counters(state, s);
}

/// The cycle after sampling: kernel, obstacle stage, ordering and funnel, either every stage over the whole batch
/// (search 0) or the planner's best-first search (search 1: planner::run_funnel_best_first); one thread, float.
void BM_Cycle(benchmark::State& state) {
  const auto& w = workload();
  Scene s(state);
  const bool best_first = state.range(3) == 1;
  std::vector<std::uint32_t> order;
  ff::kernels::OrderingWorkspace ws;
  ff::kernels::ObstacleStage stage;
  const ff::planner::FunnelWorld world{&s.checker, &s.road, &s.obstacles, &s.predictions, &s.verdicts};
  ff::planner::FunnelSettings fs;
  fs.ego_half_length = s.cost.ego_half_length, fs.ego_half_width = s.cost.ego_half_width;
  std::size_t vectors = 0, screened = 0;
  for (auto _ : state) {
    ff::kernels::evaluate(s.batch, w.path.view(), w.evaluation, s.backend, nullptr);
    ff::planner::FunnelResult result;
    if (best_first) {
      stage.begin(s.batch, w.path.view(), w.evaluation, s.obstacles, s.cost, s.backend, nullptr,
                  &s.checker.screen_disks(), &s.verdicts);
      result = ff::planner::run_funnel_best_first(s.batch, stage, order, w.path.view(), w.evaluation, s.backend,
                                                  world, fs, nullptr, &ws);
      vectors = result.stats.vectors_evaluated, screened = result.stats.vectors_screened;
    } else {
      ff::kernels::evaluate_obstacle_costs(s.batch, w.path.view(), w.evaluation, s.obstacles, s.cost, s.backend,
                                           nullptr, &s.checker.screen_disks(), &s.verdicts);
      ff::kernels::order_trajectories(s.batch, order, nullptr, &ws);
      result = ff::planner::run_funnel(s.batch, order, w.path.view(), w.evaluation, s.backend, world, fs);
      vectors = s.batch.slot_size() / ff::kernels::backend_lane_width(s.backend);
    }
    benchmark::DoNotOptimize(result.slot);
  }
  set_counters(state, s);
  state.counters["vectors_evaluated"] = static_cast<double>(vectors);
  state.counters["vectors_screened"] = static_cast<double>(best_first ? screened : vectors);
}

/// The stage's fixed cost: one obstacle 10 km away (nothing to integrate or screen; what remains is the group
/// tables, the lateral bounds and the near lists).
void BM_ObstacleStageFarAway(benchmark::State& state) {
  const auto& w = workload();
  Scene s(state);
  auto far = s.predictions;
  far.resize(1);
  for (auto& st : far[0].states)
    if (st) st->position.x += 1e4;
  const auto table = ff::planner::to_obstacle_steps(far, w.evaluation.grid.points);
  const auto checker = ff::planner::CollisionChecker::from_predictions(far, w.evaluation.grid.points);
  for (auto _ : state) {
    ff::kernels::evaluate_obstacle_costs(s.batch, w.path.view(), w.evaluation, table, s.cost, s.backend, nullptr,
                                         &checker.screen_disks(), &s.verdicts);
    benchmark::DoNotOptimize(s.batch.total_cost.data());
  }
  set_counters(state, s);
}

/// What a closed-loop cycle builds from its predictions: the kernels' obstacle table (validated, inverted) and the
/// collision checker (boxes, screen disks).
void BM_PredictionTables(benchmark::State& state) {
  Scene s(state);
  const std::size_t points = workload().evaluation.grid.points;
  for (auto _ : state) {
    ff::kernels::ObstacleSteps table = ff::planner::to_obstacle_steps(s.predictions, points);
    const auto checker = ff::planner::CollisionChecker::from_predictions(s.predictions, points);
    benchmark::DoNotOptimize(table.inv_xx.data());
    benchmark::DoNotOptimize(&checker);
  }
  // No counters: the CSV reporter needs the same counter names in every run (the obstacle count is an argument).
}

void stage_args(benchmark::internal::Benchmark* b) {
  for (int level : {0, 2, 5})
    for (int k : {3, 30})
      for (int precision : {0, 1}) b->Args({level, k, precision});
  b->ArgNames({"level", "obstacles", "double"})->Unit(benchmark::kMicrosecond);
}

BENCHMARK(BM_ObstacleStage)->Apply(stage_args);
BENCHMARK(BM_ObstacleTerms)->Apply(stage_args);
BENCHMARK(BM_Screen)->Apply(stage_args);
BENCHMARK(BM_Funnel)->Apply(stage_args);
BENCHMARK(BM_Cycle)->ArgsProduct({{0, 2, 5}, {3, 30}, {0}, {0, 1}})
    ->ArgNames({"level", "obstacles", "double", "best_first"})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ObstacleStageFarAway)->Args({0, 3, 0})->Args({2, 3, 0})->Args({5, 3, 0})
    ->ArgNames({"level", "obstacles", "double"})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PredictionTables)->Args({0, 3, 0})->Args({0, 30, 0})->Args({0, 60, 0})
    ->ArgNames({"level", "obstacles", "double"})->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
