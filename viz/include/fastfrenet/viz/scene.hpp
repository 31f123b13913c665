#pragma once
/// \file
/// Pictures of planning cycles as the paper's figures (cairo): lanelets, the goal region, obstacles at the current
/// step and their predicted paths, the reference path, the sampled trajectories coloured by cost from green
/// (cheapest) to red, infeasible ones grey, the chosen one black, and the ego. One image per cycle as PNG; a run
/// as an animated GIF (gif_writer.hpp).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fastfrenet/scenario/scenario.hpp"
#include "fastfrenet/simulation/closed_loop.hpp"
#include "fastfrenet/simulation/multi_agent.hpp"

namespace fastfrenet::viz {

using planner::Point2;

struct SampledPath {
  std::vector<Point2> points;
  double cost = 0.0;      ///< total cost (feasible ones are coloured by their rank)
  bool feasible = false;
};

/// Another planning agent of a multi-agent run: its box and its plan.
struct AgentMark {
  planner::State state;
  double length = 4.5, width = 1.8;
  std::vector<Point2> plan;
};

/// Everything one picture shows (world coordinates).
struct SceneFrame {
  const planner::Scenario* scenario = nullptr;
  const planner::PlanningProblem* problem = nullptr;  ///< its goal region is drawn (optional)
  int step = 0;
  planner::State ego;
  double ego_length = 4.508, ego_width = 1.61;
  std::vector<Point2> reference;                   ///< the reference path
  std::vector<SampledPath> samples;
  std::vector<Point2> chosen;                      ///< the chosen trajectory
  std::vector<std::vector<Point2>> predictions;    ///< predicted centre paths of the other road users
  std::vector<std::string> caption;                ///< lines of text, top left
  bool draw_ego = true;                            ///< false: no ego, no chosen trajectory (an overview)
  std::optional<Point2> view_centre;               ///< instead of look_ahead metres ahead of the ego
  std::vector<AgentMark> agents;                   ///< planning agents (multi-agent runs), drawn with their plans
  std::vector<planner::ElementId> hidden;          ///< scenario obstacles not drawn (the drives agents replace)
  std::optional<double> view_across;               ///< with view_centre: metres across (else view_width)
  // Overviews (scene_overview):
  std::vector<std::vector<Point2>> tracks;         ///< whole recorded tracks of the other road users, drawn faint
  std::vector<Point2> driven;                      ///< the ego's driven path
  std::vector<double> driven_speed;                ///< m/s at each point of `driven` (its colour, blue slow to red fast)
  std::string end_label;                           ///< written beside a marker at the path's end (the run's status)
  bool end_bad = false;                            ///< the marker in red (collision, off road, ...), else green
};

struct RenderOptions {
  int width = 1280, height = 480;  ///< pixels
  /// How a frame with an ego is framed: `fit` (default) fits the view to the ego's box, its chosen and sampled
  /// trajectories and a goal region within goal_range of the ego, with `margin` around them, for any heading and
  /// map; `look_ahead` centres it look_ahead metres ahead of the ego along its heading, view_width across. A frame
  /// with view_centre set (overviews) is centred there, view_width across.
  enum class Framing : std::uint8_t { fit, look_ahead } framing = Framing::fit;
  double view_width = 90.0;        ///< metres across the picture (with fit: at least this)
  double look_ahead = 25.0;        ///< m: the view centre lies this far ahead of the ego along its heading
  double margin = 3.0;             ///< m around what `fit` keeps in view
  double goal_range = 60.0;        ///< m: goal regions whose centre is this near the ego are kept in view
  std::size_t max_samples = 1000;  ///< at most this many sampled trajectories are drawn (evenly thinned)
};

/// Where the picture looks: its centre (world) and metres per pixel; y points up.
struct ViewWindow {
  Point2 centre;
  double metres_per_pixel = 1.0;
  int width = 0, height = 0;  ///< pixels
  /// The pixel of a world point (column, row from the top-left), unrounded.
  Point2 to_pixel(Point2 p) const noexcept {
    return {0.5 * width + (p.x - centre.x) / metres_per_pixel, 0.5 * height - (p.y - centre.y) / metres_per_pixel};
  }
  bool contains(Point2 p) const noexcept {
    const Point2 q = to_pixel(p);
    return q.x >= 0.0 && q.x <= width && q.y >= 0.0 && q.y <= height;
  }
};

/// The view render() uses for `frame` (RenderOptions::framing). Throws InvalidInput for a non-positive size.
ViewWindow view_window(const SceneFrame& frame, const RenderOptions& options = {});

/// The four corners of a box of the given length and width centred at `state`'s position along its orientation.
std::vector<Point2> box_corners(const planner::State& state, double length, double width);

/// An ARGB32 picture (premultiplied, as cairo's image surfaces), row-major, width x height.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint32_t> pixels;
};

/// Draws `frame`. Throws InvalidInput for a frame without scenario or a non-positive size.
Image render(const SceneFrame& frame, const RenderOptions& options = {});

/// The image shrunk by an integer factor (box filter over factor x factor pixels; the size rounds down).
Image downsample(const Image& image, int factor);

/// Writes `image` as PNG (throws InvalidInput naming the path when it cannot be written).
void write_png(const Image& image, const std::string& path);

/// The picture of one planning cycle from the closed loop's observer: the states of every sampled trajectory (by
/// the batch kernel, kernels::evaluate_states), their costs and feasibility, the chosen trajectory and the
/// predictions.
SceneFrame scene_from_cycle(const planner::CycleView& cycle, const planner::Scenario& scenario,
                            const planner::PlanningProblem& problem, const planner::VehicleParameters& vehicle, std::size_t max_samples = 1000);

/// The whole run of one planning problem on one picture: every lanelet, the goal region(s), the route's reference
/// path (`reference`, e.g. the first cycle's frame path), the driven path coloured by speed, the other road users'
/// recorded tracks faint and at the final step, and a marker with the status where the run ended. The view spans
/// the lanelet network (and the driven path) at the options' aspect ratio.
SceneFrame scene_overview(const planner::Scenario& scenario, const planner::PlanningProblem& problem,
                          const planner::SimulationResult& result, std::vector<Point2> reference,
                          const RenderOptions& options = {});

/// The overview of one multi-agent step around `centre`: every agent with its plan, the recorded obstacles that
/// play back (not the replaced ones).
SceneFrame scene_from_agents(const planner::AgentsStepView& step, const planner::Scenario& scenario, Point2 centre);

}  // namespace fastfrenet::viz
