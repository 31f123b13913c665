// Embeds the kernel as another planner would: a path, a state, a grid, evaluate, order.
#include <cstdio>
#include <vector>

#include "fastfrenet/kernels/evaluate.hpp"
#include "fastfrenet/kernels/ordering.hpp"
#include "fastfrenet/workload/reference_workload.hpp"

int main() {
  namespace ff = fastfrenet;
  const auto w = ff::planner::reference_workload();
  ff::soa::TrajectoryBatch batch;
  ff::planner::fill_batch(ff::planner::reference_grid(2, w.state, w.sampling), w.state, w.sampling, batch);
  ff::kernels::evaluate(batch, w.path.view(), w.evaluation, {ff::kernels::Precision::float32, ff::kernels::best_isa()});
  std::vector<std::uint32_t> order;
  ff::kernels::order_trajectories(batch, order);
  if (order.size() != 800 || !batch.feasible[order[0]]) return 1;
  std::printf("consumer: %zu trajectories, best slot %u, cost %.6f\n", order.size(), order[0], batch.total_cost[order[0]]);
  return 0;
}
