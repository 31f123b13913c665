// Writes the reference workload (level given on the command line) for the peer cross-check: the road polyline,
// the ego state, and for every trajectory its (t1, v1, d1) and x, y, heading, velocity at every point, as
// computed by FastFrenet's scalar double reference backend. Consumed by frenetix_crosscheck.py.

#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <vector>

#include "fastfrenet/kernels/evaluate.hpp"
#include "fastfrenet/workload/reference_workload.hpp"

int main(int argc, char** argv) {
  namespace ff = fastfrenet;
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s LEVEL OUT_PREFIX\n", argv[0]);
    return 2;
  }
  const int level = std::atoi(argv[1]);
  const std::string prefix = argv[2];
  const auto w = ff::planner::reference_workload();
  const auto road = ff::planner::reference_road_polyline();
  FILE* f = std::fopen((prefix + "path.csv").c_str(), "w");
  if (!f) return 1;
  for (const auto& p : road) std::fprintf(f, "%.17g,%.17g\n", p.x, p.y);
  std::fclose(f);

  const auto grid = ff::planner::reference_grid(level, w.state, w.sampling);
  ff::soa::TrajectoryBatch batch;
  ff::planner::fill_batch(grid, w.state, w.sampling, batch);
  std::vector<std::uint32_t> slots;
  for (std::uint32_t s = 0; s < batch.slot_size(); ++s)
    if (!batch.is_padding(s)) slots.push_back(s);
  ff::soa::PointStates ps;
  ff::kernels::evaluate_states(batch, slots, w.path.view(), w.evaluation,
                               {ff::kernels::Precision::float64, ff::kernels::Isa::scalar}, ps);
  f = std::fopen((prefix + "states.csv").c_str(), "w");
  if (!f) return 1;
  std::fprintf(f, "# s0 %.17g s_dot0 %.17g d0 %.17g dt %.17g points %zu\n", w.state.s, w.state.s_dot, w.state.d,
               w.evaluation.grid.dt, ps.points());
  using Q = ff::soa::PointQuantity;
  for (std::size_t k = 0; k < slots.size(); ++k) {
    const std::size_t s = slots[k], g = batch.slot_group[s];
    std::fprintf(f, "%.17g,%.17g,%.17g", batch.group_t1[g], batch.group_v1[g], batch.lateral_end(s)[0]);
    for (Q q : {Q::x, Q::y, Q::heading, Q::velocity})
      for (std::size_t i = 0; i < ps.points(); ++i) std::fprintf(f, ",%.17g", ps.value(q, k, i));
    std::fprintf(f, "\n");
  }
  std::fclose(f);
  return 0;
}
