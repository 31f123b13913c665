// fastfrenet plan SCENARIO.xml [--render DIR]: the closed loop over every planning problem of one scenario, one
// JSON line per problem; optionally the pictures of every cycle and an animated GIF of the run.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include "commands.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/viz/gif_writer.hpp"
#include "fastfrenet/viz/scene.hpp"

namespace fastfrenet::app {

int plan(const std::string& path, const planner::PlannerConfig& cfg, const std::string& render_dir, int png_every,
         const std::string& overview) {
  namespace fs = std::filesystem;
  const planner::Scenario s = planner::read_commonroad_file(path);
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
    const auto r = planner::simulate(s, problem, cfg, both);
    if (gif) gif->close();
    if (!overview.empty()) {
      // One file per planning problem: PNG as given for the first, PNG-<id>.png for others.
      fs::path file(overview);
      if (&problem != &s.planning_problems.front())
        file.replace_filename(file.stem().string() + "-" + std::to_string(problem.id) + file.extension().string());
      const viz::RenderOptions o;
      viz::write_png(viz::render(viz::scene_overview(s, problem, r, reference, o), o), file.string());
    }
    std::cout << result_json(s, fs::path(path).filename().string(), problem, r) << std::endl;
  }
  return 0;
}

}  // namespace fastfrenet::app
