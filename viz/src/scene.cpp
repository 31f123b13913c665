#include "fastfrenet/viz/scene.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <numeric>

#include "fastfrenet/frame/curvilinear_frame.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/evaluate.hpp"

namespace fastfrenet::viz {
namespace {

struct Rgb {
  double r, g, b;
};
constexpr Rgb kBackground{0.96, 0.96, 0.94}, kRoad{0.80, 0.80, 0.80}, kBound{1.0, 1.0, 1.0}, kGoal{1.0, 0.65, 0.1},
    kObstacle{0.16, 0.35, 0.75}, kPrediction{0.45, 0.62, 0.95}, kInfeasible{0.62, 0.62, 0.62}, kEgo{0.85, 0.25, 0.1},
    kReference{0.35, 0.35, 0.35}, kAgent{0.1, 0.6, 0.45};

void set(cairo_t* cr, Rgb c, double alpha = 1.0) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

/// Green (rank 0) through yellow to red (rank 1).
Rgb cost_colour(double rank) {
  return rank < 0.5 ? Rgb{2.0 * rank, 0.75, 0.1} : Rgb{1.0, 0.75 * (2.0 - 2.0 * rank), 0.1};
}

void polyline(cairo_t* cr, const std::vector<Point2>& p) {
  if (p.empty()) return;
  cairo_move_to(cr, p[0].x, p[0].y);
  for (std::size_t i = 1; i < p.size(); ++i) cairo_line_to(cr, p[i].x, p[i].y);
}

void box(cairo_t* cr, Point2 c, double heading, double length, double width) {
  const double ch = std::cos(heading), sh = std::sin(heading), hl = 0.5 * length, hw = 0.5 * width;
  const double u[4] = {hl, -hl, -hl, hl}, v[4] = {hw, hw, -hw, -hw};
  for (int i = 0; i < 4; ++i) {
    const double x = c.x + ch * u[i] - sh * v[i], y = c.y + sh * u[i] + ch * v[i];
    i == 0 ? cairo_move_to(cr, x, y) : cairo_line_to(cr, x, y);
  }
  cairo_close_path(cr);
}

/// A world-frame shape (goal regions, occupancies) as a path.
void shape_path(cairo_t* cr, const planner::Shape& s) {
  using K = planner::Shape::Kind;
  if (s.kind == K::rectangle) box(cr, s.center, s.orientation, s.length, s.width);
  if (s.kind == K::circle) {
    cairo_new_sub_path(cr);
    cairo_arc(cr, s.center.x, s.center.y, s.radius, 0.0, 2.0 * M_PI);
  }
  if (s.kind == K::polygon && !s.vertices.empty()) {
    polyline(cr, s.vertices);
    cairo_close_path(cr);
  }
}

void lanelet_path(cairo_t* cr, const planner::Lanelet& l) {
  polyline(cr, l.left);
  for (auto it = l.right.rbegin(); it != l.right.rend(); ++it) cairo_line_to(cr, it->x, it->y);
  cairo_close_path(cr);
}

}  // namespace

std::vector<Point2> box_corners(const planner::State& st, double length, double width) {
  const double c = std::cos(st.orientation), s = std::sin(st.orientation), hl = 0.5 * length, hw = 0.5 * width;
  std::vector<Point2> out;
  for (const auto& [a, b] : {std::pair{hl, hw}, std::pair{hl, -hw}, std::pair{-hl, -hw}, std::pair{-hl, hw}})
    out.push_back({st.position.x + a * c - b * s, st.position.y + a * s + b * c});
  return out;
}

ViewWindow view_window(const SceneFrame& f, const RenderOptions& o) {
  if (o.width <= 0 || o.height <= 0 || o.width > 8192 || o.height > 8192 || !(o.view_width > 0.0) ||
      !(o.margin >= 0.0) || !(o.goal_range >= 0.0))
    throw InvalidInput("render: picture size must be 1..8192 pixels, the view width > 0 m, margin and goal range >= 0");
  ViewWindow v;
  v.width = o.width, v.height = o.height;
  v.metres_per_pixel = o.view_width / o.width;
  if (f.view_centre || !f.draw_ego) {
    v.centre = f.view_centre.value_or(f.ego.position);
    if (f.view_across) {
      if (!(*f.view_across > 0.0)) throw InvalidInput("render: the frame's view width must be > 0 m");
      v.metres_per_pixel = *f.view_across / o.width;
    }
    return v;
  }
  if (o.framing == RenderOptions::Framing::look_ahead) {
    v.centre = {f.ego.position.x + o.look_ahead * std::cos(f.ego.orientation),
                f.ego.position.y + o.look_ahead * std::sin(f.ego.orientation)};
    return v;
  }
  // Fit: the bounding box of what must be seen, grown by the margin, at the picture's aspect ratio.
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  auto take = [&](Point2 p) {
    if (!(std::isfinite(p.x) && std::isfinite(p.y))) return;
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  };
  for (const Point2& p : box_corners(f.ego, f.ego_length, f.ego_width)) take(p);
  for (const Point2& p : f.chosen) take(p);
  for (const auto& sp : f.samples)
    for (const Point2& p : sp.points) take(p);
  if (f.problem)
    for (const auto& g : f.problem->goals)
      for (const auto& sh : g.position) {
        const Point2 c = sh.centre();
        if (std::hypot(c.x - f.ego.position.x, c.y - f.ego.position.y) > o.goal_range) continue;
        if (sh.kind == planner::Shape::Kind::polygon) {
          for (const Point2& p : sh.vertices) take(p);
        } else {
          const double r = sh.kind == planner::Shape::Kind::circle ? sh.radius : 0.5 * std::hypot(sh.length, sh.width);
          take({c.x - r, c.y - r}), take({c.x + r, c.y + r});
        }
      }
  const double w = x1 - x0 + 2.0 * o.margin, h = y1 - y0 + 2.0 * o.margin;
  const double across = std::max({o.view_width, w, h * o.width / o.height});
  v.centre = {0.5 * (x0 + x1), 0.5 * (y0 + y1)};
  v.metres_per_pixel = across / o.width;
  return v;
}

Image render(const SceneFrame& f, const RenderOptions& o) {
  if (!f.scenario) throw InvalidInput("render: the frame has no scenario");
  const ViewWindow view = view_window(f, o);
  Image img{o.width, o.height, std::vector<std::uint32_t>(static_cast<std::size_t>(o.width) * o.height)};
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
      cairo_image_surface_create_for_data(reinterpret_cast<unsigned char*>(img.pixels.data()), CAIRO_FORMAT_ARGB32,
                                          o.width, o.height, o.width * 4),
      cairo_surface_destroy);
  std::unique_ptr<cairo_t, decltype(&cairo_destroy)> context(cairo_create(surface.get()), cairo_destroy);
  cairo_t* cr = context.get();
  set(cr, kBackground);
  cairo_paint(cr);

  // World -> pixels: view_window's centre and scale, y up.
  const double scale = 1.0 / view.metres_per_pixel;
  const Point2 centre = view.centre;
  cairo_save(cr);
  cairo_translate(cr, 0.5 * o.width, 0.5 * o.height);
  cairo_scale(cr, scale, -scale);
  cairo_translate(cr, -centre.x, -centre.y);
  const double px = 1.0 / scale;  // one pixel in metres
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);

  for (const auto& l : f.scenario->lanelets) {
    lanelet_path(cr, l);
    set(cr, kRoad);
    cairo_fill(cr);
  }
  cairo_set_line_width(cr, 1.5 * px);
  for (const auto& l : f.scenario->lanelets) {
    set(cr, kBound);
    polyline(cr, l.left);
    cairo_stroke(cr);
    polyline(cr, l.right);
    cairo_stroke(cr);
  }
  if (f.problem)
    for (const auto& g : f.problem->goals) {
      for (const auto& s : g.position) shape_path(cr, s);
      for (auto id : g.lanelets)
        if (const auto* l = f.scenario->lanelet(id)) lanelet_path(cr, *l);
      set(cr, kGoal, 0.35);
      cairo_fill_preserve(cr);
      set(cr, kGoal, 0.9);
      cairo_stroke(cr);
    }
  // Reference path, dashed.
  const double dash[] = {6.0 * px, 4.0 * px};
  cairo_set_dash(cr, dash, 2, 0.0);
  set(cr, kReference);
  polyline(cr, f.reference);
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0.0);

  // Sampled trajectories: infeasible grey below, feasible by cost rank with the cheapest drawn last (on top).
  std::vector<std::size_t> feasible, infeasible;
  for (std::size_t i = 0; i < f.samples.size(); ++i) (f.samples[i].feasible ? feasible : infeasible).push_back(i);
  std::sort(feasible.begin(), feasible.end(), [&](std::size_t a, std::size_t b) { return f.samples[a].cost > f.samples[b].cost; });
  const std::size_t total = feasible.size() + infeasible.size();
  const std::size_t stride = std::max<std::size_t>(1, (total + o.max_samples - 1) / std::max<std::size_t>(1, o.max_samples));
  cairo_set_line_width(cr, 1.0 * px);
  for (std::size_t i = 0; i < infeasible.size(); i += stride) {
    set(cr, kInfeasible, 0.5);
    polyline(cr, f.samples[infeasible[i]].points);
    cairo_stroke(cr);
  }
  for (std::size_t i = 0; i < feasible.size(); i += stride) {
    const double rank = feasible.size() > 1 ? 1.0 - static_cast<double>(i) / static_cast<double>(feasible.size() - 1) : 0.0;
    set(cr, cost_colour(rank), 0.8);
    polyline(cr, f.samples[feasible[i]].points);
    cairo_stroke(cr);
  }
  // Overview: the other road users' whole tracks, faint; the driven path coloured by speed.
  cairo_set_line_width(cr, 1.5 * px);
  for (const auto& t : f.tracks) {
    set(cr, kPrediction, 0.35);
    polyline(cr, t);
    cairo_stroke(cr);
  }
  if (f.driven.size() > 1) {
    double v_max = 1e-9;
    for (double v : f.driven_speed) v_max = std::max(v_max, v);
    cairo_set_line_width(cr, 4.0 * px);
    for (std::size_t i = 1; i < f.driven.size(); ++i) {
      const double v = i < f.driven_speed.size() ? f.driven_speed[i] : 0.0;
      const double u = std::clamp(v / v_max, 0.0, 1.0);
      set(cr, {u, 0.2, 1.0 - u});
      cairo_move_to(cr, f.driven[i - 1].x, f.driven[i - 1].y);
      cairo_line_to(cr, f.driven[i].x, f.driven[i].y);
      cairo_stroke(cr);
    }
  }
  // Obstacles at this step and their predictions.
  cairo_set_line_width(cr, 2.0 * px);
  for (const auto& p : f.predictions) {
    set(cr, kPrediction, 0.9);
    polyline(cr, p);
    cairo_stroke(cr);
  }
  for (const auto& obstacle : f.scenario->obstacles) {
    if (std::find(f.hidden.begin(), f.hidden.end(), obstacle.id) != f.hidden.end()) continue;
    for (const auto& s : obstacle.occupancy_at(f.step)) {
      shape_path(cr, s);
      set(cr, kObstacle, 0.85);
      cairo_fill(cr);
    }
  }
  // A vehicle: its path ahead (line width `path` pixels), then its box filled, outlined in black.
  auto vehicle = [&](const std::vector<Point2>& ahead, Rgb path_colour, double path_alpha, double path,
                     const planner::State& st, double length, double width, Rgb fill, double outline) {
    cairo_set_line_width(cr, path * px);
    set(cr, path_colour, path_alpha);
    polyline(cr, ahead);
    cairo_stroke(cr);
    box(cr, st.position, st.orientation, length, width);
    set(cr, fill);
    cairo_fill_preserve(cr);
    set(cr, {0, 0, 0});
    cairo_set_line_width(cr, outline * px);
    cairo_stroke(cr);
  };
  for (const auto& a : f.agents) vehicle(a.plan, kAgent, 0.9, 2.0, a.state, a.length, a.width, kAgent, 1.0);
  if (f.draw_ego) vehicle(f.chosen, {0, 0, 0}, 1.0, 3.0, f.ego, f.ego_length, f.ego_width, kEgo, 1.5);
  Point2 end_pixel{};
  if (!f.driven.empty()) {
    const Point2 e = f.driven.back();
    cairo_arc(cr, e.x, e.y, 8.0 * px, 0.0, 2.0 * M_PI);
    set(cr, f.end_bad ? Rgb{0.85, 0.1, 0.1} : Rgb{0.1, 0.65, 0.2});
    cairo_fill_preserve(cr);
    set(cr, {0, 0, 0});
    cairo_set_line_width(cr, 1.5 * px);
    cairo_stroke(cr);
    end_pixel = view.to_pixel(e);
  }
  cairo_restore(cr);
  if (!f.end_label.empty() && !f.driven.empty()) {
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_font_size(cr, 15.0);
    set(cr, {0.1, 0.1, 0.1});
    cairo_move_to(cr, std::clamp(end_pixel.x + 12.0, 0.0, o.width - 160.0), std::clamp(end_pixel.y - 10.0, 40.0, o.height - 30.0));
    cairo_show_text(cr, f.end_label.c_str());
  }

  // Caption and a scale bar.
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 16.0);
  double y = 24.0;
  for (const auto& line : f.caption) {
    set(cr, {0.1, 0.1, 0.1});
    cairo_move_to(cr, 12.0, y);
    cairo_show_text(cr, line.c_str());
    y += 20.0;
  }
  double bar_m = 10.0;  // 10, 50, 100, 500 ... m: at least 60 pixels long
  for (const double m : {10.0, 50.0, 100.0, 500.0, 1000.0, 5000.0})
    if ((bar_m = m) * scale >= 60.0) break;
  const double bar = bar_m * scale;
  cairo_set_line_width(cr, 2.0);
  cairo_move_to(cr, 12.0, o.height - 16.0);
  cairo_line_to(cr, 12.0 + bar, o.height - 16.0);
  cairo_stroke(cr);
  cairo_move_to(cr, 16.0 + bar, o.height - 11.0);
  cairo_show_text(cr, (std::to_string(static_cast<int>(bar_m)) + " m").c_str());
  cairo_surface_flush(surface.get());
  return img;
}

Image downsample(const Image& in, int factor) {
  if (factor < 1 || in.width / factor < 1 || in.height / factor < 1) throw InvalidInput("downsample: bad factor");
  Image out{in.width / factor, in.height / factor, {}};
  out.pixels.resize(static_cast<std::size_t>(out.width) * out.height);
  const std::uint32_t n = static_cast<std::uint32_t>(factor * factor);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      std::uint32_t sum[4] = {0, 0, 0, 0};
      for (int dy = 0; dy < factor; ++dy)
        for (int dx = 0; dx < factor; ++dx) {
          const std::uint32_t p = in.pixels[static_cast<std::size_t>(y * factor + dy) * in.width + x * factor + dx];
          for (int c = 0; c < 4; ++c) sum[c] += (p >> (8 * c)) & 0xff;
        }
      std::uint32_t q = 0;
      for (int c = 0; c < 4; ++c) q |= ((sum[c] + n / 2) / n) << (8 * c);
      out.pixels[static_cast<std::size_t>(y) * out.width + x] = q;
    }
  return out;
}

void write_png(const Image& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 || image.pixels.size() != static_cast<std::size_t>(image.width) * image.height)
    throw InvalidInput("write_png: empty or inconsistent image for " + path);
  std::vector<std::uint32_t> copy = image.pixels;  // cairo wants a mutable buffer
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
      cairo_image_surface_create_for_data(reinterpret_cast<unsigned char*>(copy.data()), CAIRO_FORMAT_ARGB32,
                                          image.width, image.height, image.width * 4),
      cairo_surface_destroy);
  if (cairo_surface_write_to_png(surface.get(), path.c_str()) != CAIRO_STATUS_SUCCESS)
    throw InvalidInput("write_png: cannot write " + path);
}

SceneFrame scene_from_cycle(const planner::CycleView& cycle, const planner::Scenario& scenario,
                            const planner::PlanningProblem& problem, const planner::VehicleParameters& vehicle, std::size_t max_samples) {
  SceneFrame f;
  f.scenario = &scenario, f.problem = &problem, f.step = cycle.record.step, f.ego = cycle.ego;
  f.ego_length = vehicle.length, f.ego_width = vehicle.width;
  const auto& path = cycle.frame.path();
  for (std::size_t i = 0; i < path.knots(); i += 4) f.reference.push_back({path.x()[i], path.y()[i]});
  // Every sampled trajectory's points (thinned evenly to max_samples), from the same kernel as the planner's.
  std::vector<std::uint32_t> slots(cycle.order.begin(), cycle.order.end());
  if (max_samples > 0 && slots.size() > max_samples) {
    std::vector<std::uint32_t> thin;
    for (std::size_t i = 0; i < max_samples; ++i) thin.push_back(slots[i * slots.size() / max_samples]);
    slots.swap(thin);
  }
  using Q = soa::PointQuantity;
  if (!slots.empty()) {
    soa::PointStates states;
    const Q only[] = {Q::x, Q::y};
    kernels::evaluate_states(cycle.batch, slots, cycle.frame.view(), cycle.settings, cycle.backend, states, only);
    for (std::size_t k = 0; k < states.size(); ++k) {
      SampledPath p;
      p.cost = cycle.batch.total_cost[slots[k]];
      p.feasible = cycle.batch.feasible[slots[k]] != 0;
      for (std::size_t i = 0; i < states.points(); ++i) p.points.push_back({states.value(Q::x, k, i), states.value(Q::y, k, i)});
      f.samples.push_back(std::move(p));
    }
  }
  const auto& chosen = cycle.funnel.states;
  if (chosen.size() > 0)
    for (std::size_t i = 0; i < chosen.points(); ++i) f.chosen.push_back({chosen.value(Q::x, 0, i), chosen.value(Q::y, 0, i)});
  for (const auto& o : cycle.predictions) {
    std::vector<Point2> line;
    for (const auto& s : o.states)
      if (s) line.push_back(s->position);
    if (line.size() > 1) f.predictions.push_back(std::move(line));
  }
  char text[160];
  std::snprintf(text, sizeof text, "%s  step %d  t = %.1f s  v = %.1f m/s", scenario.benchmark_id.c_str(), f.step,
                f.step * scenario.dt, cycle.ego.velocity);
  f.caption.emplace_back(text);
  std::snprintf(text, sizeof text, "%s, target %.1f m/s (%s), %zu of %zu feasible",
                std::string(planner::outcome_name(cycle.record.outcome)).c_str(), cycle.record.target_speed,
                std::string(planner::speed_reason_name(cycle.record.speed_reason)).c_str(), cycle.record.feasible,
                cycle.record.trajectories);
  f.caption.emplace_back(text);
  return f;
}

SceneFrame scene_overview(const planner::Scenario& scenario, const planner::PlanningProblem& problem,
                          const planner::SimulationResult& r, std::vector<Point2> reference, const RenderOptions& o) {
  SceneFrame f;
  f.scenario = &scenario, f.problem = &problem, f.step = r.final_step, f.draw_ego = false;
  f.reference = std::move(reference);
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  auto take = [&](Point2 p) { x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y); };
  for (const auto& l : scenario.lanelets) {
    for (const Point2& p : l.left) take(p);
    for (const Point2& p : l.right) take(p);
  }
  for (const auto& st : r.ego) f.driven.push_back(st.position), f.driven_speed.push_back(st.velocity), take(st.position);
  if (!(x0 <= x1)) take(problem.initial.position);
  for (const auto& ob : scenario.obstacles) {
    if (ob.role != planner::Obstacle::Role::dynamic_obstacle || ob.trajectory.empty()) continue;
    std::vector<Point2> track;
    if (ob.initial) track.push_back(ob.initial->position);
    for (const auto& st : ob.trajectory) track.push_back(st.position);
    f.tracks.push_back(std::move(track));
  }
  const double margin = 5.0;
  f.view_centre = Point2{0.5 * (x0 + x1), 0.5 * (y0 + y1)};
  f.view_across = std::max({x1 - x0 + 2 * margin, (y1 - y0 + 2 * margin) * o.width / o.height, 10.0});
  const std::string status(planner::status_name(r.status));
  f.end_label = status + " (step " + std::to_string(r.final_step) + ")";
  f.end_bad = status.rfind("goal_reached", 0) != 0;
  char text[200];
  std::snprintf(text, sizeof text, "%s  problem %lld: %s", scenario.benchmark_id.c_str(), static_cast<long long>(problem.id),
                r.message.c_str());
  f.caption.emplace_back(text);
  double v_max = 0.0;
  for (double v : f.driven_speed) v_max = std::max(v_max, v);
  std::snprintf(text, sizeof text, "driven path: blue 0 m/s .. red %.1f m/s", v_max);
  f.caption.emplace_back(text);
  return f;
}

SceneFrame scene_from_agents(const planner::AgentsStepView& step, const planner::Scenario& scenario, Point2 centre) {
  SceneFrame f;
  f.scenario = &scenario, f.step = step.step, f.draw_ego = false, f.view_centre = centre;
  f.hidden.assign(step.replaced.begin(), step.replaced.end());
  for (const planner::Peer& p : step.agents) {
    AgentMark a;
    a.state = p.now, a.length = p.prediction.length, a.width = p.prediction.width;
    for (const auto& s : p.prediction.states)
      if (s) a.plan.push_back(s->position);
    f.agents.push_back(std::move(a));
  }
  char text[160];
  std::snprintf(text, sizeof text, "%s  step %d  t = %.1f s  %zu agents", scenario.benchmark_id.c_str(), f.step,
                f.step * scenario.dt, step.agents.size());
  f.caption.emplace_back(text);
  return f;
}

}  // namespace fastfrenet::viz
