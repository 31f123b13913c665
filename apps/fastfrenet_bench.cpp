// fastfrenet-bench: the reference workload of the paper's timing table (docs/benchmarks.md), printed as a table.
// Stages per repetition: sample (grid + coefficients into the batch), evaluate (fused kernel), order (feasible
// first, by cost). Medians over repetitions after a warm-up of at least 5 cycles and 100 ms (or --warmup N); peak
// RSS per configuration (VmHWM, reset before it).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "fastfrenet/funnel/collision.hpp"
#include "fastfrenet/funnel/funnel.hpp"
#include "fastfrenet/funnel/road_boundary.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/evaluate.hpp"
#include "fastfrenet/kernels/obstacles.hpp"
#include "fastfrenet/kernels/ordering.hpp"
#include "fastfrenet/viz/chart.hpp"
#include "fastfrenet/workload/reference_workload.hpp"
#include <nlohmann/json.hpp>

namespace ff = fastfrenet;
using Clock = std::chrono::steady_clock;

#if defined(FASTFRENET_HAVE_CUDA)
int run_cuda_bench(const std::vector<int>& levels, int repetitions, const std::string& json, int obstacles);  // bench_cuda.cpp
#endif

namespace {

struct Options {
  std::vector<int> levels{0, 1, 2, 3, 4, 5};
  std::vector<int> threads{1, 0};  // 0 = all
  std::vector<ff::kernels::Precision> precisions{ff::kernels::Precision::float32, ff::kernels::Precision::float64};
  int repetitions = 21;
  int warmup = -1;  ///< --warmup N: exactly N warm-up cycles (-1: at least 5 and 100 ms)
  std::string json;
  std::string plot;               ///< --plot FILE.png: the scaling figure
  std::vector<double> peer_ms;    ///< --peer-ms: the peer's total ms per level of --levels (a dashed line)
  std::vector<ff::viz::Series> peer_series;  ///< --peer-json: the peer's lines as given (trajectories, ms)
  ff::kernels::Isa isa = ff::kernels::best_isa();
  int obstacles = 0;  ///< the obstacle variant of BENCHMARK.md with K obstacles (0: none)
  bool cuda = false;  ///< --backend cuda: the GPU table (apps/bench_cuda.cpp) instead of the CPU one
  bool profile_obstacles = false;  ///< --profile-obstacles: the obstacle stage's work counts per level
  /// --search: with obstacles, the planner's best-first search (the obstacle stage on demand) or the full stages
  /// one after the other (obstacle stage over the batch, ordering, funnel).
  bool best_first = true;
};


struct Result {
  int level;
  std::size_t trajectories;
  ff::kernels::Precision precision;
  int threads;
  double sample, evaluate, obstacles, order, funnel, total;  // median ms
  double peak_rss_mb;
  std::size_t feasible;
  std::string outcome = {};  // of the funnel (obstacle variant only)
  std::size_t checked = 0, rejected_collision = 0, rejected_road = 0, screened_hits = 0, screened_clear = 0;
  std::size_t vectors = 0, vectors_evaluated = 0;  // of the obstacle stage (best-first search: those it ran)
  std::size_t vectors_screened = 0;                 // those whose collision screen ran (the evaluated included)
  double screen_ms = 0, states_ms = 0, collision_ms = 0, road_ms = 0;  // of the last repetition
  ff::kernels::ObstacleStageProfile profile = {};  // --profile-obstacles only
};

/// The paper's calculation-time figure: time per cycle against trajectories, log-log, the total for each precision
/// and thread count, the stages for float on one thread, and the peer's line when its figures are given.
void write_scaling_plot(const std::vector<struct Result>& results, const struct Options& o);

[[noreturn]] void usage(const std::string& problem) {
  std::cerr << "fastfrenet-bench: " << problem << "\n"
            << "usage: fastfrenet-bench [--levels 0-5|2,5] [--threads 1,all] [--precision float,double]\n"
            << "                        [--repetitions N] [--warmup N] [--isa scalar|avx2|avx512] [--obstacles K]\n"
            << "                        [--json FILE]\n"
            << "                        [--backend cpu|cuda] [--plot FILE.png [--peer-ms MS,...] [--peer-json FILE]]\n"
            << "  --plot: the scaling figure (log-log time per cycle against trajectories); --peer-ms: the peer's\n"
            << "          total ms per level of --levels, drawn beside it; --peer-json FILE: the peer's lines from a\n"
            << "          JSON file {\"label\": ..., \"series\": [{\"label\": ..., \"trajectories\": [...], \"ms\": [...]}]}\n"
            << "          (bench/peer-frenetix-0.4.0.json: the figures of ../shared/reference/BENCHMARK.md)\n"
            << "  --backend cuda: the workload on the GPU (kernel, ordering and end-to-end times; float);\n"
            << "                 needs a build with the CUDA toolkit and a device\n"
            << "  --profile-obstacles: with --obstacles, also the obstacle stage's work per level (vectors,\n"
            << "          calls per obstacle culled / closed form / quadrature by node count; one thread)\n"
            << "  --search best-first|full: with --obstacles, the planner's search (obstacle terms of the\n"
            << "          candidates the choice needs, in rounds) or every stage over the whole batch (default best-first)\n"
            << "  --warmup N: exactly N warm-up cycles per measurement (default: at least 5 and 100 ms; a fixed\n"
            << "              count makes the work deterministic, as bench/ab-instructions needs)\n"
            << "  --obstacles K: the obstacle variant of BENCHMARK.md (K = 3 there; more are placed the same way);\n"
            << "                 adds the obstacle cost stage and the funnel (collision and road checks to the\n"
            << "                 first valid candidate, or the emergency trajectory)\n";
  std::exit(2);
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(item);
  return out;
}

/// The whole of `s` as a number (std::stoi or std::stod), else usage naming `what`.
template <class T>
T parse_number(const std::string& s, const char* what) {
  std::size_t used = 0;
  T v{};
  try {
    if constexpr (std::is_same_v<T, int>) v = std::stoi(s, &used);
    else v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || s.empty()) usage(std::string("bad ") + what + " '" + s + "'");
  return v;
}

int parse_int(const std::string& s, const char* what) { return parse_number<int>(s, what); }

/// The peer's figures for the scaling plot from a JSON file: {"label": NAME, "series": [{"label": ..., "trajectories":
/// [N...], "ms": [MS...]}]}; every count and time positive and finite, one time per count. Errors name file and field.
std::vector<ff::viz::Series> read_peer_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) usage("--peer-json: cannot read '" + path + "'");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    usage("--peer-json: '" + path + "' is not valid JSON: " + e.what());
  }
  if (!j.is_object() || !j.contains("series") || !j["series"].is_array() || j["series"].empty())
    usage("--peer-json: '" + path + "' needs a non-empty 'series' array");
  const std::string name = j.contains("label") && j["label"].is_string() ? j["label"].get<std::string>() : "peer";
  std::vector<ff::viz::Series> out;
  for (std::size_t k = 0; k < j["series"].size(); ++k) {
    const auto& s = j["series"][k];
    const std::string where = "--peer-json: '" + path + "' series[" + std::to_string(k) + "]";
    if (!s.is_object() || !s.contains("trajectories") || !s.contains("ms") || !s["trajectories"].is_array() ||
        !s["ms"].is_array() || s["ms"].size() != s["trajectories"].size() || s["ms"].empty())
      usage(where + " needs arrays 'trajectories' and 'ms' of the same, non-zero length");
    ff::viz::Series line;
    line.label = name + (s.contains("label") && s["label"].is_string() ? ", " + s["label"].get<std::string>() : "");
    line.dashed = true;
    for (std::size_t i = 0; i < s["ms"].size(); ++i) {
      const auto &n = s["trajectories"][i], &ms = s["ms"][i];
      if (!n.is_number() || !ms.is_number() || !(n.get<double>() > 0) || !(ms.get<double>() > 0) ||
          !std::isfinite(n.get<double>()) || !std::isfinite(ms.get<double>()))
        usage(where + " point " + std::to_string(i) + ": trajectories and ms must be positive numbers");
      line.x.push_back(n.get<double>()), line.y.push_back(ms.get<double>());
    }
    out.push_back(std::move(line));
  }
  return out;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage("missing value after " + a);
      return argv[++i];
    };
    if (a == "--levels") {
      o.levels.clear();
      for (const auto& item : split(value())) {
        const auto dash = item.find('-');
        if (dash != std::string::npos) {
          const int lo = parse_int(item.substr(0, dash), "level"), hi = parse_int(item.substr(dash + 1), "level");
          if (lo > hi) usage("empty level range '" + item + "'");
          for (int l = lo; l <= hi; ++l) o.levels.push_back(l);
        } else {
          o.levels.push_back(parse_int(item, "level"));
        }
      }
      for (int l : o.levels)
        if (l < 0 || l > 7) usage("levels must be in 0..7");
    } else if (a == "--threads") {
      o.threads.clear();
      for (const auto& item : split(value())) {
        const int t = item == "all" ? 0 : parse_int(item, "thread count");
        if (t < 0) usage("thread counts must be >= 1 or 'all'");
        o.threads.push_back(t);
      }
    } else if (a == "--precision") {
      o.precisions.clear();
      for (const auto& item : split(value())) {
        if (item == "float") o.precisions.push_back(ff::kernels::Precision::float32);
        else if (item == "double") o.precisions.push_back(ff::kernels::Precision::float64);
        else usage("precision must be float or double, got '" + item + "'");
      }
    } else if (a == "--repetitions") {
      o.repetitions = parse_int(value(), "repetition count");
      if (o.repetitions < 1) usage("--repetitions must be >= 1");
    } else if (a == "--warmup") {
      o.warmup = parse_int(value(), "warm-up count");
      if (o.warmup < 0) usage("--warmup must be >= 0");
    } else if (a == "--isa") {
      const std::string v = value();
      if (v == "scalar") o.isa = ff::kernels::Isa::scalar;
      else if (v == "avx2") o.isa = ff::kernels::Isa::avx2;
      else if (v == "avx512") o.isa = ff::kernels::Isa::avx512;
      else usage("unknown ISA '" + v + "'");
      if (!ff::kernels::isa_supported(o.isa)) usage("ISA '" + v + "' is not supported on this machine");
    } else if (a == "--backend") {
      const std::string v = value();
      if (v != "cpu" && v != "cuda") usage("--backend must be cpu or cuda");
      o.cuda = v == "cuda";
#if !defined(FASTFRENET_HAVE_CUDA)
      if (o.cuda) usage("this build has no CUDA backend (the CUDA toolkit was not found at configure time)");
#endif
    } else if (a == "--obstacles") {
      o.obstacles = parse_int(value(), "obstacle count");
      if (o.obstacles < 0 || o.obstacles > 1000) usage("--obstacles must be in 0..1000");
    } else if (a == "--search") {
      const std::string v = value();
      if (v != "best-first" && v != "full") usage("--search must be best-first or full, got '" + v + "'");
      o.best_first = v == "best-first";
    } else if (a == "--profile-obstacles") {
      o.profile_obstacles = true;
    } else if (a == "--json") {
      o.json = value();
    } else if (a == "--plot") {
      o.plot = value();
    } else if (a == "--peer-ms") {
      for (const std::string& item : split(value())) {
        const double ms = parse_number<double>(item, "--peer-ms value");
        if (!(ms > 0.0)) usage("--peer-ms values must be > 0 ms");
        o.peer_ms.push_back(ms);
      }
    } else if (a == "--peer-json") {
      o.peer_series = read_peer_json(value());
    } else if (a == "--help" || a == "-h") {
      usage("help");
    } else {
      usage("unknown argument '" + a + "'");
    }
  }
  if (o.levels.empty() || o.threads.empty() || o.precisions.empty()) usage("empty selection");
  if (o.profile_obstacles && o.obstacles == 0) usage("--profile-obstacles needs --obstacles K (K > 0)");
  if (!o.peer_ms.empty() && o.peer_ms.size() != o.levels.size())
    usage("--peer-ms needs one value per level of --levels (" + std::to_string(o.levels.size()) + ")");
  return o;
}

void reset_peak_rss() {
  std::ofstream f("/proc/self/clear_refs");
  if (f) f << "5";
}

double peak_rss_mb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0.0;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

Result run(const ff::planner::ReferenceWorkload& w, int level, ff::kernels::Precision precision, int threads,
           const Options& o) {
  const ff::kernels::Executor executor(threads);
  const ff::kernels::Backend backend{precision, o.isa};
  ff::soa::TrajectoryBatch batch;
  ff::kernels::OrderingWorkspace ws;
  std::vector<std::uint32_t> order;
  const ff::kernels::ReferencePathView path = w.path.view();
  std::vector<double> t_sample, t_eval, t_obst, t_order, t_funnel, t_total;
  const auto predictions = ff::planner::reference_predictions(w, static_cast<std::size_t>(o.obstacles));
  const ff::kernels::ObstacleSteps obstacles = ff::planner::to_obstacle_steps(predictions, w.evaluation.grid.points);
  const auto checker = ff::planner::CollisionChecker::from_predictions(predictions, w.evaluation.grid.points);
  const auto road = ff::planner::RoadBoundary::from_scenario(ff::planner::reference_road(w));
  std::vector<ff::kernels::ScreenVerdict> verdicts;  // the collision screen runs inside the obstacle stage
  const ff::planner::FunnelWorld world{&checker, &road, &obstacles, &predictions, &verdicts};
  ff::planner::FunnelSettings funnel_settings;
  funnel_settings.ego_half_length = 0.5 * w.vehicle.length, funnel_settings.ego_half_width = 0.5 * w.vehicle.width;
  ff::planner::FunnelResult funnel;
  const ff::kernels::ObstacleCostSettings obstacle_settings{.ego_half_length = 0.5 * w.vehicle.length,
                                                            .ego_half_width = 0.5 * w.vehicle.width};
  ff::kernels::ObstacleStage stage;
  const bool best_first = o.obstacles > 0 && o.best_first;
  // Best first, the obstacle stage and the ordering run inside the funnel's search (their times are its stats).
  auto funnel_stage = [&] {
    if (best_first)
      funnel = ff::planner::run_funnel_best_first(batch, stage, order, path, w.evaluation, backend, world,
                                                  funnel_settings, &executor, &ws);
    else if (o.obstacles > 0)
      funnel = ff::planner::run_funnel(batch, order, path, w.evaluation, backend, world, funnel_settings);
  };
  auto obstacle_stage = [&] {
    if (best_first)
      stage.begin(batch, path, w.evaluation, obstacles, obstacle_settings, backend, &executor, &checker.screen_disks(),
                  &verdicts);
    else if (o.obstacles > 0)
      ff::kernels::evaluate_obstacle_costs(batch, path, w.evaluation, obstacles, obstacle_settings, backend, &executor,
                                           &checker.screen_disks(), &verdicts);
  };
  auto order_stage = [&] {
    if (!best_first) ff::kernels::order_trajectories(batch, order, &executor, &ws);
  };
  reset_peak_rss();
  // Warm-up: at least 5 cycles and 100 ms, so that fresh memory (page faults) and clocks settle first (or exactly
  // --warmup cycles).
  int warmup = 0;
  const auto start = Clock::now();
  auto warming = [&] {
    if (o.warmup >= 0) return warmup < o.warmup;
    return warmup < 5 || Clock::now() - start < std::chrono::milliseconds(100);
  };
  for (; warming(); ++warmup) {
    ff::planner::fill_batch(ff::planner::reference_grid(level, w.state, w.sampling), w.state, w.sampling, batch);
    ff::kernels::evaluate(batch, path, w.evaluation, backend, &executor);
    obstacle_stage();
    order_stage();
    funnel_stage();
  }
  for (int r = 0; r < o.repetitions; ++r) {
    const auto t0 = Clock::now();
    const ff::planner::SamplingGrid grid = ff::planner::reference_grid(level, w.state, w.sampling);
    ff::planner::fill_batch(grid, w.state, w.sampling, batch);
    const auto t1 = Clock::now();
    ff::kernels::evaluate(batch, path, w.evaluation, backend, &executor);
    const auto t2 = Clock::now();
    obstacle_stage();
    const auto t2b = Clock::now();
    order_stage();
    const auto t3 = Clock::now();
    funnel_stage();
    const auto t4 = Clock::now();
    t_sample.push_back(ms(t1 - t0));
    t_eval.push_back(ms(t2 - t1));
    if (best_first) {  // the search's own split of its time
      t_obst.push_back(ms(t2b - t2) + funnel.stats.obstacles_ms);
      t_order.push_back(funnel.stats.order_ms);
      t_funnel.push_back(ms(t4 - t3) - funnel.stats.obstacles_ms - funnel.stats.order_ms);
    } else {
      t_obst.push_back(ms(t2b - t2));
      t_order.push_back(ms(t3 - t2b));
      t_funnel.push_back(ms(t4 - t3));
    }
    t_total.push_back(ms(t4 - t0));
  }
  std::size_t feasible = 0;
  for (std::uint32_t s : order) feasible += batch.feasible[s];
  Result r{level, batch.trajectory_count, precision, executor.threads(), median(t_sample), median(t_eval),
           median(t_obst), median(t_order), median(t_funnel), median(t_total), peak_rss_mb(), feasible};
  if (o.obstacles > 0) {
    r.outcome = ff::planner::outcome_name(funnel.outcome);
    r.checked = funnel.stats.checked, r.rejected_collision = funnel.stats.rejected_collision;
    r.rejected_road = funnel.stats.rejected_road;
    r.screened_hits = funnel.stats.screened_hits, r.screened_clear = funnel.stats.screened_clear;
    r.screen_ms = funnel.stats.screen_ms, r.states_ms = funnel.stats.states_ms;
    r.collision_ms = funnel.stats.collision_ms, r.road_ms = funnel.stats.road_ms;
    r.vectors = batch.slot_size() / ff::kernels::backend_lane_width(backend);
    r.vectors_evaluated = best_first ? funnel.stats.vectors_evaluated : r.vectors;
    r.vectors_screened = best_first ? funnel.stats.vectors_screened : r.vectors;
  }
  if (o.profile_obstacles) {
    ff::planner::fill_batch(ff::planner::reference_grid(level, w.state, w.sampling), w.state, w.sampling, batch);
    ff::kernels::evaluate(batch, path, w.evaluation, backend, &executor);
    r.profile = ff::kernels::profile_obstacle_stage(batch, path, w.evaluation, obstacles, obstacle_settings, backend,
                                                    &checker.screen_disks(), &verdicts);
  }
  return r;
}

void write_scaling_plot(const std::vector<Result>& results, const Options& o) {
  std::vector<ff::viz::Series> series;
  const int all = static_cast<int>(std::thread::hardware_concurrency());
  for (auto p : o.precisions)
    for (int t : o.threads) {
      ff::viz::Series s;
      s.label = std::string("total, ") + std::string(ff::kernels::precision_name(p)) + ", " +
                (t == 0 ? std::to_string(all) : std::to_string(t)) + " thread" + ((t == 0 ? all : t) == 1 ? "" : "s");
      for (const Result& r : results)
        if (r.precision == p && r.threads == (t == 0 ? all : t)) s.x.push_back(r.trajectories), s.y.push_back(r.total);
      if (!s.x.empty()) series.push_back(std::move(s));
    }
  const char* stages[] = {"sample", "evaluate", "order"};
  for (int k = 0; k < 3; ++k) {
    ff::viz::Series s;
    s.label = std::string(stages[k]) + ", float, 1 thread";
    s.dashed = true;
    for (const Result& r : results)
      if (r.precision == ff::kernels::Precision::float32 && r.threads == 1)
        s.x.push_back(r.trajectories), s.y.push_back(k == 0 ? r.sample : k == 1 ? r.evaluate : r.order);
    if (!s.x.empty()) series.push_back(std::move(s));
  }
  if (!o.peer_ms.empty()) {
    ff::viz::Series s;
    s.label = "peer (given), 1 thread";
    for (std::size_t i = 0; i < o.levels.size(); ++i) {  // the trajectory count of each level, as measured
      const auto r = std::find_if(results.begin(), results.end(), [&](const Result& q) { return q.level == o.levels[i]; });
      if (r != results.end()) s.x.push_back(static_cast<double>(r->trajectories)), s.y.push_back(o.peer_ms[i]);
    }
    series.push_back(std::move(s));
  }
  series.insert(series.end(), o.peer_series.begin(), o.peer_series.end());
  ff::viz::ChartOptions c;
  c.title = "FastFrenet reference workload: time per planning cycle";
  c.x_label = "trajectories", c.y_label = "ms per cycle (median)";
  c.log_x = c.log_y = true;
  c.caption = {"ISA " + std::string(ff::kernels::isa_name(o.isa)) + ", " + std::to_string(o.repetitions) +
               " repetitions, " + std::to_string(o.obstacles) + " obstacles"};
  ff::viz::write_png(ff::viz::line_chart(series, c), o.plot);
}

/// The obstacle stage's work per result (docs/benchmarks.md, "Obstacle stage profile").
void print_obstacle_profiles(const std::vector<Result>& results) {
  std::printf("\nCollision screen work in the obstacle stage (one thread; vector tests)\n\n");
  std::printf("| level | precision | lanes | groups with a table | screened vector-points | inner-disk tests | "
              "outer-disk tests | outer disks prefiltered |\n|---|---|---|---|---|---|---|---|\n");
  for (const Result& r : results) {
    if (r.threads != 1) continue;
    const auto& c = r.profile.stage;
    std::printf("| %d | %s | %zu | %llu | %llu | %llu | %llu | %llu |\n", r.level,
                std::string(ff::kernels::precision_name(r.precision)).c_str(), r.profile.lane_width,
                static_cast<unsigned long long>(c.groups), static_cast<unsigned long long>(c.screen_points), static_cast<unsigned long long>(c.screen_inner_tests),
                static_cast<unsigned long long>(c.screen_outer_tests),
                static_cast<unsigned long long>(c.screen_outer_skipped));
  }
  std::printf("\nObstacle stage work (one thread; a call = one vector of lanes x one point x one present obstacle, "
              "counted by the costliest path of its lanes)\n\n");
  std::printf("| level | precision | lanes | vectors | all infeasible | proven colliding | vector-points | obstacle "
              "| calls | culled (reach) | culled (axes) | closed form | quad 4 | quad 6 | quad 8 | quad 12 | "
              "active lanes | closed-form lanes | quadrature lanes |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Result& r : results) {
    if (r.threads != 1) continue;
    const auto& p = r.profile;
    ff::kernels::ProbabilityCounters total;
    for (const auto& c : p.obstacle) {
      total.calls += c.calls, total.culled_by_reach += c.culled_by_reach, total.culled_by_axis += c.culled_by_axis;
      total.closed_form += c.closed_form, total.lanes_active += c.lanes_active;
      total.lanes_closed_form += c.lanes_closed_form, total.lanes_quadrature += c.lanes_quadrature;
      for (int q = 0; q < 4; ++q) total.quadrature[q] += c.quadrature[q];
    }
    for (std::size_t k = 0; k <= p.obstacle.size(); ++k) {
      const bool all = k == p.obstacle.size();  // the last row: every obstacle
      const auto& c = all ? total : p.obstacle[k];
      if (!all && (c.calls == 0 || p.obstacle.size() > 5)) continue;  // many obstacles: the total only
      std::printf("| %d | %s | %zu | %llu | %llu | %llu | %llu | %s | %llu | %llu | %llu | %llu | %llu | %llu | %llu "
                  "| %llu | %llu | %llu | %llu |\n",
                  r.level, std::string(ff::kernels::precision_name(r.precision)).c_str(), p.lane_width,
                  static_cast<unsigned long long>(p.stage.vectors),
                  static_cast<unsigned long long>(p.stage.vectors_infeasible),
                  static_cast<unsigned long long>(p.stage.vectors_proven_colliding),
                  static_cast<unsigned long long>(p.stage.vector_points), all ? std::string("all").c_str() : std::to_string(k).c_str(),
                  static_cast<unsigned long long>(c.calls), static_cast<unsigned long long>(c.culled_by_reach),
                  static_cast<unsigned long long>(c.culled_by_axis), static_cast<unsigned long long>(c.closed_form),
                  static_cast<unsigned long long>(c.quadrature[0]), static_cast<unsigned long long>(c.quadrature[1]),
                  static_cast<unsigned long long>(c.quadrature[2]), static_cast<unsigned long long>(c.quadrature[3]),
                  static_cast<unsigned long long>(c.lanes_active), static_cast<unsigned long long>(c.lanes_closed_form),
                  static_cast<unsigned long long>(c.lanes_quadrature));
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
#if defined(FASTFRENET_HAVE_CUDA)
    if (o.cuda) return run_cuda_bench(o.levels, o.repetitions, o.json, o.obstacles);
#endif
    const ff::planner::ReferenceWorkload w = ff::planner::reference_workload();
    std::vector<Result> results;
    std::printf("FastFrenet reference workload (docs/benchmarks.md): ISA %s, %u hardware threads, %d repetitions, "
                "%d obstacles%s, medians\n\n",
                std::string(ff::kernels::isa_name(o.isa)).c_str(), std::thread::hardware_concurrency(),
                o.repetitions, o.obstacles,
                o.obstacles == 0 ? "" : o.best_first ? " (best-first search)" : " (full stages)");
    std::printf("| level | trajectories | feasible | precision | threads | sample ms | evaluate ms | obstacles ms | "
                "order ms | funnel ms | total ms | ns/traj | peak RSS MB |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int level : o.levels)
      for (auto p : o.precisions)
        for (int t : o.threads) {
          const Result r = run(w, level, p, t, o);
          results.push_back(r);
          std::printf("| %d | %zu | %zu | %s | %d | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.1f | %.1f |\n",
                      r.level, r.trajectories, r.feasible,
                      std::string(ff::kernels::precision_name(r.precision)).c_str(), r.threads, r.sample, r.evaluate,
                      r.obstacles, r.order, r.funnel, r.total, r.total * 1e6 / r.trajectories, r.peak_rss_mb);
          std::fflush(stdout);
        }
    if (o.profile_obstacles) print_obstacle_profiles(results);
    if (!o.json.empty()) {
      std::ofstream f(o.json);
      if (!f) throw ff::InvalidInput("cannot write --json file '" + o.json + "'");
      f << "{\"isa\": \"" << ff::kernels::isa_name(o.isa) << "\", \"repetitions\": " << o.repetitions
        << ", \"results\": [";
      for (std::size_t i = 0; i < results.size(); ++i) {
        const Result& r = results[i];
        f << (i ? ",\n  " : "\n  ") << "{\"level\": " << r.level << ", \"trajectories\": " << r.trajectories
          << ", \"feasible\": " << r.feasible << ", \"precision\": \"" << ff::kernels::precision_name(r.precision)
          << "\", \"threads\": " << r.threads << ", \"obstacles\": " << o.obstacles
          << ", \"median_ms\": {\"sample\": " << r.sample << ", \"evaluate\": " << r.evaluate
          << ", \"obstacles\": " << r.obstacles << ", \"order\": " << r.order << ", \"funnel\": " << r.funnel
          << ", \"total\": " << r.total
          << "}, \"ns_per_trajectory\": " << r.total * 1e6 / r.trajectories << ", \"peak_rss_mb\": " << r.peak_rss_mb;
        if (o.obstacles > 0)
          f << ", \"funnel\": {\"outcome\": \"" << r.outcome << "\", \"checked\": " << r.checked
            << ", \"rejected_collision\": " << r.rejected_collision << ", \"rejected_road\": " << r.rejected_road
            << ", \"screened_hits\": " << r.screened_hits << ", \"screened_clear\": " << r.screened_clear
            << ", \"last_ms\": {\"screen\": " << r.screen_ms << ", \"states\": " << r.states_ms
            << ", \"collision\": " << r.collision_ms << ", \"road\": " << r.road_ms << "}, \"search\": \""
            << (o.best_first ? "best-first" : "full") << "\", \"vectors\": " << r.vectors
            << ", \"vectors_evaluated\": " << r.vectors_evaluated << ", \"vectors_screened\": " << r.vectors_screened << "}";
        f << "}";
      }
      f << "\n]}\n";
    }
    if (!o.plot.empty()) write_scaling_plot(results, o);
  } catch (const std::exception& e) {
    std::cerr << "fastfrenet-bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
