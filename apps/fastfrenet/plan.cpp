// fastfrenet plan SCENARIO.xml [--render DIR]: the closed loop over every planning problem of one scenario, one
// JSON line per problem; optionally the pictures of every cycle and an animated GIF of the run.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include "commands.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/viz/gif_writer.hpp"
#include "fastfrenet/viz/chart.hpp"
#include "fastfrenet/viz/scene.hpp"

namespace fastfrenet::app {

namespace {

/// PNG as given for a scenario's first planning problem, STEM-ID.png beside it for the others.
std::string per_problem(const std::string& png, const planner::Scenario& s, const planner::PlanningProblem& problem) {
  std::filesystem::path file(png);
  if (&problem != &s.planning_problems.front())
    file.replace_filename(file.stem().string() + "-" + std::to_string(problem.id) + file.extension().string());
  return file.string();
}

/// The stages' time per cycle, stacked, with the median and the worst cycle named.
viz::Image profile_chart(const planner::Scenario& s, const planner::PlanningProblem& problem,
                         const planner::SimulationResult& r) {
  std::vector<viz::Series> layers(4);
  const char* names[] = {"behaviour + kernel", "obstacles", "order", "funnel"};
  std::vector<double> total;
  for (std::size_t k = 0; k < 4; ++k) layers[k].label = names[k];
  for (const auto& c : r.cycles) {
    for (auto& l : layers) l.x.push_back(c.step);
    layers[0].y.push_back(c.kernel_ms), layers[1].y.push_back(c.obstacles_ms);
    layers[2].y.push_back(c.order_ms), layers[3].y.push_back(c.funnel_ms);
    total.push_back(c.total_ms);
  }
  if (total.empty()) throw InvalidInput("--profile: the run had no planning cycle (" + r.message + ")");
  std::vector<double> sorted = total;
  std::sort(sorted.begin(), sorted.end());
  const auto worst = std::max_element(total.begin(), total.end()) - total.begin();
  viz::ChartOptions o;
  o.title = s.benchmark_id + " problem " + std::to_string(problem.id) + ": planning time per cycle";
  o.x_label = "time step", o.y_label = "ms per cycle";
  char line[200];
  std::snprintf(line, sizeof line, "median %.3f ms, worst %.3f ms at step %d (%s); %zu cycles", sorted[sorted.size() / 2],
                total[worst], r.cycles[worst].step, std::string(planner::outcome_name(r.cycles[worst].outcome)).c_str(),
                total.size());
  o.caption = {line};
  return viz::stacked_chart(layers, o);
}

}  // namespace

namespace {

/// Set by SIGINT/SIGTERM while a GIF is being rendered: the next cycle stops the run and the GIF is finished.
std::atomic<bool> g_render_interrupted{false};
extern "C" void on_render_interrupt(int) { g_render_interrupted = true; }
struct RenderInterrupted {};

/// SIGINT and SIGTERM set the flag for the lifetime of this object (then the previous handlers again).
class InterruptGuard {
 public:
  InterruptGuard() : int_(std::signal(SIGINT, on_render_interrupt)), term_(std::signal(SIGTERM, on_render_interrupt)) {}
  ~InterruptGuard() { std::signal(SIGINT, int_), std::signal(SIGTERM, term_); }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  void (*int_)(int);
  void (*term_)(int);
};

}  // namespace

int plan(const std::string& path, const planner::PlannerConfig& cfg, const std::string& render_dir, int png_every,
         const std::string& overview, const std::string& profile) {
  namespace fs = std::filesystem;
  // While a GIF is written an interrupt ends the run at the next cycle and the file is closed validly (a process
  // killed by the signal would leave a GIF without its trailer).
  std::optional<InterruptGuard> guard;
  if (!render_dir.empty()) guard.emplace();
  const planner::Scenario s = planner::read_commonroad_file(path);
  if (s.planning_problems.empty()) throw InvalidInput("plan: " + path + " has no planning problem");
  for (const auto& problem : s.planning_problems) {
    const std::string name = safe_file_name(s.benchmark_id) + "-" + std::to_string(problem.id);
    planner::CycleObserver observer;
    std::optional<viz::GifWriter> gif;
    const viz::RenderOptions options;
    std::size_t cycle = 0;
    if (!render_dir.empty()) {
      std::error_code ec;
      fs::create_directories(fs::path(render_dir) / name, ec);
      if (ec) throw InvalidInput("--render: cannot create " + (fs::path(render_dir) / name).string() + ": " + ec.message());
      // The GIF at half size, every other cycle, shown in real time: a run of minutes stays a few megabytes.
      gif.emplace((fs::path(render_dir) / (name + ".gif")).string(), options.width / 2, options.height / 2,
                  static_cast<int>(std::lround(200.0 * s.dt)));
      observer = [&](const planner::CycleView& view) {
        if (g_render_interrupted) throw RenderInterrupted{};
        const bool png = png_every > 0 && cycle % static_cast<std::size_t>(png_every) == 0;
        const bool frame = cycle % 2 == 0;
        if (png || frame) {
          const viz::Image image = viz::render(viz::scene_from_cycle(view, s, problem, cfg.vehicle), options);
          if (png) {
            char file[32];
            std::snprintf(file, sizeof file, "step_%05d.png", view.record.step);
            viz::write_png(image, (fs::path(render_dir) / name / file).string());
          }
          if (frame) gif->add(viz::downsample(image, 2));
        }
        ++cycle;
      };
    }
    // The overview needs the route's reference path: the first cycle's frame path.
    std::vector<viz::Point2> reference;
    planner::CycleObserver both = observer;
    if (!overview.empty())
      both = [&](const planner::CycleView& view) {
        if (reference.empty()) {
          const auto& p = view.frame.path();
          for (std::size_t i = 0; i < p.knots(); i += 2) reference.push_back({p.x()[i], p.y()[i]});
        }
        if (observer) observer(view);
      };
    planner::SimulationResult r;
    try {
      r = planner::simulate(s, problem, cfg, both);
    } catch (const RenderInterrupted&) {
      gif->close();
      std::cerr << "fastfrenet plan: interrupted after " << cycle << " cycles of problem " << problem.id << "; "
                << (fs::path(render_dir) / (name + ".gif")).string() << " holds " << gif->frames()
                << " frames (nothing else of this run or later problems was written)\n";
      return 130;
    }
    if (gif) gif->close();
    if (!overview.empty()) {
      const viz::RenderOptions o;
      viz::write_png(viz::render(viz::scene_overview(s, problem, r, reference, o), o), per_problem(overview, s, problem));
    }
    if (!profile.empty()) viz::write_png(profile_chart(s, problem, r), per_problem(profile, s, problem));
    std::cout << result_json(s, fs::path(path).filename().string(), problem, r) << std::endl;
  }
  return 0;
}

}  // namespace fastfrenet::app
