// Google Benchmark timings of the curvilinear frame on the reference road (300 m, points every 0.5 m).

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "fastfrenet/frame/curvilinear_frame.hpp"
#include "fastfrenet/frame/spline_fit.hpp"
#include "fastfrenet/workload/reference_workload.hpp"

namespace ff = fastfrenet;

namespace {

const std::vector<ff::planner::Point2>& road() {
  static const std::vector<ff::planner::Point2> r = ff::planner::reference_road_polyline();
  return r;
}

const ff::planner::CurvilinearFrame& frame() {
  static const ff::planner::CurvilinearFrame f(ff::planner::ReferencePath::from_polyline(road(), 0.5));
  return f;
}

/// Points near the road with the arc length they were made from (the hint a tracker would have).
struct Query {
  ff::planner::Point2 q;
  double s;
};
std::vector<Query> queries(std::size_t n, double hint_error) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> s(5.0, 295.0), d(-4.0, 4.0), e(-hint_error, hint_error);
  std::vector<Query> out;
  for (std::size_t i = 0; i < n; ++i) {
    const double si = s(rng);
    out.push_back({frame().to_cartesian(si, d(rng)), si + e(rng)});
  }
  return out;
}

void BM_FrameFromPolyline(benchmark::State& state) {
  for (auto _ : state) {
    const ff::planner::CurvilinearFrame f(ff::planner::ReferencePath::from_polyline(road(), 0.5));
    benchmark::DoNotOptimize(f.view().segments.data());
  }
}

/// Smoothing-spline fit of the 300 m centre line (default tolerance 1 cm) and the frame on it.
void BM_FrameFromSplineFit(benchmark::State& state) {
  for (auto _ : state) {
    const ff::planner::CurvilinearFrame f(ff::planner::fit_reference_path(road()).path);
    benchmark::DoNotOptimize(f.view().segments.data());
  }
}

void BM_ProjectWithHint(benchmark::State& state) {
  const auto qs = queries(1024, 1.0);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& q = qs[i++ & 1023];
    benchmark::DoNotOptimize(frame().project(q.q, q.s));
  }
}

void BM_ProjectGlobal(benchmark::State& state) {
  const auto qs = queries(1024, 0.0);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(frame().project(qs[i++ & 1023].q));
}

/// 10,000 points along one trajectory-like curve (each seeded by the previous one).
void BM_ProjectBatch10000(benchmark::State& state) {
  std::vector<ff::planner::Point2> pts;
  for (int k = 0; k < 10000; ++k) pts.push_back(frame().to_cartesian(10.0 + 0.028 * k, 1.5 * std::sin(0.001 * k)));
  std::vector<ff::planner::Projection> out(pts.size());
  for (auto _ : state) {
    frame().project(pts, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["ns_per_point"] = benchmark::Counter(10000.0, benchmark::Counter::kIsIterationInvariantRate |
                                                                   benchmark::Counter::kInvert);
}

void BM_StateToFrenet(benchmark::State& state) {
  const auto qs = queries(1024, 1.0);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& q = qs[i++ & 1023];
    ff::planner::CartesianState c;
    c.x = q.q.x, c.y = q.q.y, c.heading = 0.1, c.velocity = 10.0;
    benchmark::DoNotOptimize(frame().to_frenet(c, q.s));
  }
}

BENCHMARK(BM_FrameFromPolyline)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FrameFromSplineFit)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ProjectWithHint);
BENCHMARK(BM_ProjectGlobal)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ProjectBatch10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StateToFrenet);

}  // namespace

BENCHMARK_MAIN();
