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

int plan(const std::string& path, const planner::PlannerConfig& cfg, const std::string& render_dir, int png_every) {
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
    const auto r = planner::simulate(s, problem, cfg, observer);
    if (gif) gif->close();
    std::cout << result_json(s, fs::path(path).filename().string(), problem, r) << std::endl;
  }
  return 0;
}

}  // namespace fastfrenet::app
