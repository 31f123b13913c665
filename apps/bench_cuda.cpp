// fastfrenet-bench --backend cuda: the reference workload on the GPU. Per level: the sampling on the host, then
// the CUDA evaluator (upload, fused kernel, device ordering, download of the best 16), timed by CUDA events per
// stage and end to end by the host clock; medians of the repetitions, and a check against the CPU (feasible count
// and best trajectory equal).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "fastfrenet/kernels/cuda/evaluator.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/evaluate.hpp"
#include "fastfrenet/kernels/obstacles.hpp"
#include "fastfrenet/kernels/ordering.hpp"
#include "fastfrenet/workload/reference_workload.hpp"

namespace ff = fastfrenet;

namespace {

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

}  // namespace

int run_cuda_bench(const std::vector<int>& levels, int repetitions, const std::string& json, int obstacle_count) {
  namespace cuda = ff::kernels::cuda;
  if (!cuda::available()) {
    std::fprintf(stderr, "fastfrenet-bench: --backend cuda: %s\n", cuda::device_description().c_str());
    return 1;
  }
  const auto w = ff::planner::reference_workload();
  const ff::kernels::ObstacleSteps obstacles = ff::planner::reference_obstacles(w, static_cast<std::size_t>(obstacle_count));
  const ff::kernels::ObstacleCostSettings obstacle_settings{.ego_half_length = 0.5 * w.vehicle.length,
                                                            .ego_half_width = 0.5 * w.vehicle.width};
  const ff::kernels::ObstacleSteps* with = obstacle_count > 0 ? &obstacles : nullptr;
  cuda::Evaluator gpu;
  std::printf("FastFrenet reference workload on %s (docs/benchmarks.md): float, %d obstacles (terms in the same pass, "
              "no collision screen), %d repetitions, medians\n\n",
              cuda::device_description().c_str(), obstacle_count, repetitions);
  std::printf("| level | trajectories | feasible | sample ms | upload ms | kernel ms | order ms | download ms | "
              "end-to-end ms | ns/traj (end to end) | CPU check |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::ofstream out;
  if (!json.empty()) {
    out.open(json);
    if (!out) throw ff::InvalidInput("cannot write --json file '" + json + "'");
    out << "{\"backend\": \"cuda\", \"device\": \"" << cuda::device_description() << "\", \"obstacles\": " << obstacle_count
        << ", \"results\": [";
  }
  bool first = true;
  for (int level : levels) {
    ff::soa::TrajectoryBatch batch;
    std::vector<double> sample, upload, kernel, order, download, total;
    cuda::Results r;
    for (int rep = 0; rep < repetitions + 5; ++rep) {  // 5 warm-up calls (allocation, graph capture)
      const auto t0 = std::chrono::steady_clock::now();
      ff::planner::fill_batch(ff::planner::reference_grid(level, w.state, w.sampling), w.state, w.sampling, batch);
      const double s = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      r = gpu.evaluate(batch, w.path.view(), w.evaluation, 16, false, with, obstacle_settings);
      if (rep < 5) continue;
      sample.push_back(s), upload.push_back(r.timing.upload_ms), kernel.push_back(r.timing.kernel_ms);
      order.push_back(r.timing.order_ms), download.push_back(r.timing.download_ms), total.push_back(r.timing.total_ms);
    }
    // The CPU's answer for the same batch.
    const ff::kernels::Backend cpu{ff::kernels::Precision::float32, ff::kernels::best_isa()};
    ff::kernels::evaluate(batch, w.path.view(), w.evaluation, cpu);
    if (with) ff::kernels::evaluate_obstacle_costs(batch, w.path.view(), w.evaluation, obstacles, obstacle_settings, cpu);
    std::vector<std::uint32_t> cpu_order;
    ff::kernels::order_trajectories(batch, cpu_order);
    std::size_t cpu_feasible = 0;
    for (std::uint32_t s : cpu_order) cpu_feasible += batch.feasible[s];
    const bool same_best = !r.top.empty() && cpu_feasible > 0 &&
                           std::abs(batch.total_cost[r.top[0]] - batch.total_cost[cpu_order[0]]) <=
                               1e-4 * std::max(1.0, std::abs(batch.total_cost[cpu_order[0]]));
    const char* check = r.feasible == cpu_feasible && same_best ? "ok" : "MISMATCH";
    std::printf("| %d | %zu | %zu | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.1f | %s |\n", level,
                batch.trajectory_count, r.feasible, median_of(sample), median_of(upload), median_of(kernel),
                median_of(order), median_of(download), median_of(total),
                median_of(total) * 1e6 / static_cast<double>(batch.trajectory_count), check);
    std::fflush(stdout);
    if (out) {
      out << (first ? "\n  " : ",\n  ") << "{\"level\": " << level << ", \"trajectories\": " << batch.trajectory_count
          << ", \"feasible\": " << r.feasible << ", \"cpu_feasible\": " << cpu_feasible
          << ", \"median_ms\": {\"sample\": " << median_of(sample) << ", \"upload\": " << median_of(upload)
          << ", \"kernel\": " << median_of(kernel) << ", \"order\": " << median_of(order)
          << ", \"download\": " << median_of(download) << ", \"end_to_end\": " << median_of(total)
          << "}, \"cpu_check\": \"" << check << "\"}";
      first = false;
    }
  }
  if (out) out << "\n]}\n";
  return 0;
}
