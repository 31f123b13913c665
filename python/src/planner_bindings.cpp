/// \file
/// The scenario and closed-loop API for Python: CommonRoad files, the YAML configuration, simulate() with a
/// per-cycle callback, a Python predictor and a Python weight adapter plugged into the C++ loop.
#include <nanobind/stl/function.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "arrays.hpp"
#include "bindings.hpp"
#include "fastfrenet/scenario/solution.hpp"
#include "fastfrenet/simulation/closed_loop.hpp"
#include "fastfrenet/simulation/config.hpp"

namespace fastfrenet::python {
namespace {

using planner::PlannerConfig;
using planner::Scenario;
using planner::SimulationResult;

void extent(const std::vector<planner::Shape>& shapes, double& length, double& width) {
  length = width = 0.0;
  for (const auto& s : shapes) {
    if (s.kind == planner::Shape::Kind::rectangle) length = std::max(length, s.length), width = std::max(width, s.width);
    else if (s.kind == planner::Shape::Kind::circle) length = std::max(length, 2 * s.radius), width = std::max(width, 2 * s.radius);
    else if (!s.vertices.empty()) {
      double x0 = s.vertices[0].x, x1 = x0, y0 = s.vertices[0].y, y1 = y0;
      for (const auto& v : s.vertices) x0 = std::min(x0, v.x), x1 = std::max(x1, v.x), y0 = std::min(y0, v.y), y1 = std::max(y1, v.y);
      length = std::max(length, x1 - x0), width = std::max(width, y1 - y0);
    }
  }
}

/// A Python predictor: predictor(step, points, dt) -> list of dicts, one per road user, with id, length, width,
/// optional type (default "car") and mass, x, y, orientation (arrays of `points`), cov ((points, 3): xx, xy, yy) and
/// optional valid (bool array: False where the road user is not there). Called with the GIL held.
std::vector<planner::PredictedObstacle> call_predictor(nb::handle fn, int step, std::size_t points, double dt) {
  nb::gil_scoped_acquire gil;
  const nb::object out = fn(step, points, dt);
  std::vector<planner::PredictedObstacle> r;
  for (nb::handle item : out) {
    const nb::dict d = nb::cast<nb::dict>(item);
    for (auto [k, v] : d) {
      const auto key = nb::cast<std::string>(k);
      static const char* allowed[] = {"id", "type", "length", "width", "mass", "x", "y", "orientation", "cov", "valid"};
      if (std::none_of(std::begin(allowed), std::end(allowed), [&](const char* a) { return key == a; }))
        throw InvalidInput("the predictor returned an unknown key '" + key +
                           "' (known: id, type, length, width, mass, x, y, orientation, cov, valid)");
    }
    for (const char* need : {"id", "length", "width", "x", "y", "orientation", "cov"})
      if (!d.contains(need)) throw InvalidInput(std::string("the predictor's obstacle has no '") + need + "'");
    planner::PredictedObstacle p;
    p.id = nb::cast<planner::ElementId>(d["id"]);
    p.type = d.contains("type") ? nb::cast<std::string>(d["type"]) : std::string("car");
    p.length = nb::cast<double>(d["length"]), p.width = nb::cast<double>(d["width"]);
    p.mass = d.contains("mass") ? nb::cast<double>(d["mass"]) : 0.0;
    p.vulnerable = p.type == "pedestrian" || p.type == "bicycle" || p.type == "motorcycle";
    const std::string name = "predictor obstacle " + std::to_string(p.id);
    require_finite(p.length, (name + " length").c_str());
    require_finite(p.width, (name + " width").c_str());
    if (!(p.length > 0 && p.width > 0)) throw InvalidInput(name + ": length and width must be > 0");
    std::size_t n = 0, nc = 0;
    const auto x = checked_matrix(nb::cast<nb::ndarray<nb::ro>>(d["x"]), 0, (name + " x").c_str(), &n);
    const auto y = checked_matrix(nb::cast<nb::ndarray<nb::ro>>(d["y"]), 0, (name + " y").c_str());
    const auto o = checked_matrix(nb::cast<nb::ndarray<nb::ro>>(d["orientation"]), 0, (name + " orientation").c_str());
    const auto c = checked_matrix(nb::cast<nb::ndarray<nb::ro>>(d["cov"]), 3, (name + " cov").c_str(), &nc);
    if (n != points || y.size() != points || o.size() != points || nc != points)
      throw InvalidInput(name + ": x, y, orientation and cov must have " + std::to_string(points) + " rows (the horizon's points)");
    std::vector<bool> valid(points, true);
    if (d.contains("valid")) {
      const auto vv = nb::cast<std::vector<bool>>(d["valid"]);
      if (vv.size() != points) throw InvalidInput(name + ": valid must have " + std::to_string(points) + " entries");
      valid = vv;
    }
    p.states.resize(points);
    for (std::size_t i = 0; i < points; ++i)
      if (valid[i]) {
        planner::PredictedState s;
        s.position = {x[i], y[i]}, s.orientation = o[i];
        s.cov_xx = c[3 * i], s.cov_xy = c[3 * i + 1], s.cov_yy = c[3 * i + 2];
        if (!(s.cov_xx >= 0 && s.cov_yy >= 0 && s.cov_xx * s.cov_yy - s.cov_xy * s.cov_xy >= 0))
          throw InvalidInput(name + ": cov at row " + std::to_string(i) + " is not positive semi-definite");
        p.states[i] = s;
      }
    r.push_back(std::move(p));
  }
  return r;
}

/// A Python weight adapter: adapter(features: dict, weights: dict) -> dict (the terms to change) or None.
void call_adapter(nb::handle fn, const planner::SituationFeatures& f, kernels::CostWeights& w) {
  nb::gil_scoped_acquire gil;
  nb::dict features, weights;
  const auto names = planner::SituationFeatures::names();
  for (std::size_t i = 0; i < names.size(); ++i) features[std::string(names[i]).c_str()] = f.values[i];
  for (std::size_t t = 0; t < soa::kNumCostTerms; ++t)
    weights[std::string(soa::cost_term_name(static_cast<soa::CostTerm>(t))).c_str()] = w.weight[t];
  const nb::object out = fn(features, weights);
  if (out.is_none()) return;
  for (auto [k, v] : nb::cast<nb::dict>(out)) {
    const auto key = nb::cast<std::string>(k);
    bool found = false;
    for (std::size_t t = 0; t < soa::kNumCostTerms; ++t)
      if (soa::cost_term_name(static_cast<soa::CostTerm>(t)) == key) w.weight[t] = nb::cast<double>(v), found = true;
    if (!found) throw InvalidInput("the weight adapter returned an unknown cost term '" + key + "'");
  }
}

nb::dict cycle_dict(const planner::CycleView& c) {
  nb::dict d;
  d["step"] = c.record.step;
  d["outcome"] = std::string(planner::outcome_name(c.record.outcome));
  d["target_speed"] = c.record.target_speed;
  d["speed_reason"] = std::string(planner::speed_reason_name(c.record.speed_reason));
  d["trajectories"] = c.record.trajectories;
  d["feasible_count"] = c.record.feasible;
  d["ego"] = nb::make_tuple(c.ego.position.x, c.ego.position.y, c.ego.orientation, c.ego.velocity);
  std::vector<double> cost;
  std::vector<std::uint8_t> feasible;
  std::vector<std::uint32_t> slots;
  for (std::size_t s = 0; s < c.batch.slot_size(); ++s)
    if (!c.batch.is_padding(s)) slots.push_back(static_cast<std::uint32_t>(s)), cost.push_back(c.batch.total_cost[s]),
                                feasible.push_back(c.batch.feasible[s]);
  d["slots"] = owned(std::move(slots));
  d["total_cost"] = owned(std::move(cost));
  d["feasible"] = owned(std::move(feasible));
  d["order"] = owned(std::vector<std::uint32_t>(c.order.begin(), c.order.end()));
  d["chosen_slot"] = c.funnel.slot;
  using Q = soa::PointQuantity;
  for (const Q q : {Q::x, Q::y, Q::heading, Q::velocity, Q::acceleration, Q::curvature}) {
    std::vector<double> v;
    if (c.funnel.states.size() > 0) {
      const auto row = c.funnel.states.row(q, 0);
      v.assign(row.begin(), row.end());
    }
    d[("chosen_" + std::string(soa::point_quantity_name(q))).c_str()] = owned(std::move(v));
  }
  return d;
}

PlannerConfig config_from(nb::handle config) {
  if (config.is_none()) return PlannerConfig::defaults();
  if (nb::isinstance<PlannerConfig>(config)) return nb::cast<PlannerConfig>(config);
  if (nb::isinstance<nb::dict>(config)) {
    // JSON is YAML: the dict goes through the same parser (and its key checks) as a file.
    const nb::object json = nb::module_::import_("json").attr("dumps")(config);
    return planner::load_planner_config(nb::cast<std::string>(json));
  }
  throw InvalidInput("config must be None, a fastfrenet.Config (load_config) or a dict of sections");
}

const planner::PlanningProblem& problem_of(const Scenario& s, std::optional<planner::ElementId> id) {
  if (s.planning_problems.empty()) throw InvalidInput("the scenario has no planning problem");
  if (!id) return s.planning_problems.front();
  for (const auto& p : s.planning_problems)
    if (p.id == *id) return p;
  throw InvalidInput("the scenario has no planning problem " + std::to_string(*id));
}

}  // namespace

void bind_planner(nb::module_& m) {
  nb::class_<Scenario>(m, "Scenario", "A CommonRoad scenario (read_scenario).")
      .def_ro("benchmark_id", &Scenario::benchmark_id)
      .def_ro("version", &Scenario::version)
      .def_ro("dt", &Scenario::dt)
      .def_ro("warnings", &Scenario::warnings)
      .def_prop_ro("lanelet_count", [](const Scenario& s) { return s.lanelets.size(); })
      .def_prop_ro("obstacle_count", [](const Scenario& s) { return s.obstacles.size(); })
      .def_prop_ro("planning_problems", [](const Scenario& s) {
        std::vector<planner::ElementId> ids;
        for (const auto& p : s.planning_problems) ids.push_back(p.id);
        return ids;
      }, "the planning problems' ids")
      .def("initial_state", [](const Scenario& s, std::optional<planner::ElementId> id) {
        const auto& st = problem_of(s, id).initial;
        nb::dict d;
        d["time_step"] = st.time_step, d["x"] = st.position.x, d["y"] = st.position.y;
        d["orientation"] = st.orientation, d["velocity"] = st.velocity, d["acceleration"] = st.acceleration;
        return d;
      }, nb::arg("problem") = nb::none())
      .def("obstacles_at", [](const Scenario& s, int step) {
        std::vector<double> x, y, o, v, len, wid;
        std::vector<std::int64_t> ids;
        for (const auto& ob : s.obstacles) {
          if (ob.role != planner::Obstacle::Role::dynamic_obstacle) continue;
          const auto st = ob.state_at(step);
          if (!st) continue;
          double l = 0, w = 0;
          extent(ob.shape, l, w);
          ids.push_back(static_cast<std::int64_t>(ob.id)), x.push_back(st->position.x), y.push_back(st->position.y);
          o.push_back(st->orientation), v.push_back(st->velocity), len.push_back(l), wid.push_back(w);
        }
        nb::dict d;
        d["id"] = owned(std::move(ids)), d["x"] = owned(std::move(x)), d["y"] = owned(std::move(y));
        d["orientation"] = owned(std::move(o)), d["velocity"] = owned(std::move(v));
        d["length"] = owned(std::move(len)), d["width"] = owned(std::move(wid));
        return d;
      }, nb::arg("step"), "the dynamic obstacles' states at a time step (what a causal predictor may see)");

  m.def("read_scenario", [](const std::string& path) {
    nb::gil_scoped_release release;
    return planner::read_commonroad_file(path);
  }, nb::arg("path"), "Reads a CommonRoad 2020a/2018b XML file (InvalidInput names the file and line).");
  m.def("parse_scenario", [](const std::string& xml) {
    nb::gil_scoped_release release;
    return planner::read_commonroad(xml);
  }, nb::arg("xml"), "Reads a CommonRoad document from a string.");

  nb::class_<PlannerConfig>(m, "Config", "The planner configuration (docs/configuration.md).")
      .def_prop_ro("level", [](const PlannerConfig& c) { return c.level; })
      .def_prop_ro("tracking", [](const PlannerConfig& c) {
        return std::string(c.tracking == PlannerConfig::Tracking::perfect ? "perfect" : "single_track");
      })
      .def_prop_ro("weights", [](const PlannerConfig& c) {
        nb::dict d;
        for (std::size_t t = 0; t < soa::kNumCostTerms; ++t)
          d[std::string(soa::cost_term_name(static_cast<soa::CostTerm>(t))).c_str()] = c.evaluation.weights.weight[t];
        return d;
      });
  m.def("load_config", [](nb::handle source) {
    if (source.is_none()) return PlannerConfig::defaults();
    if (nb::isinstance<nb::dict>(source)) return config_from(source);
    const std::string text = nb::cast<std::string>(nb::str(source));
    const nb::object os_path = nb::module_::import_("os.path");
    if (nb::cast<bool>(os_path.attr("isfile")(text))) return planner::load_planner_config_file(text);
    if (text.find(':') == std::string::npos && text.find('{') == std::string::npos)
      throw InvalidInput("load_config: '" + text + "' is neither a file nor a YAML document");
    return planner::load_planner_config(text);
  }, nb::arg("source") = nb::none(),
     "A configuration from a YAML file path, YAML text, a dict of sections, or None (the defaults).");

  nb::class_<SimulationResult>(m, "SimulationResult", "How a closed-loop run ended and what the ego did.")
      .def_prop_ro("status", [](const SimulationResult& r) { return std::string(planner::status_name(r.status)); })
      .def_ro("message", &SimulationResult::message)
      .def_ro("final_step", &SimulationResult::final_step)
      .def_ro("scenario_side", &SimulationResult::scenario_side)
      .def_ro("route_replans", &SimulationResult::route_replans)
      .def_prop_ro("success", [](const SimulationResult& r) { return planner::status_name(r.status).rfind("goal_reached", 0) == 0; },
                   "the paper's success: any goal_reached* status")
      .def_prop_ro("states", [](const SimulationResult& r) {
        std::vector<std::int64_t> t;
        std::vector<double> x, y, o, v, a, steer;
        for (std::size_t i = 0; i < r.ego.size(); ++i) {
          t.push_back(r.ego[i].time_step), x.push_back(r.ego[i].position.x), y.push_back(r.ego[i].position.y);
          o.push_back(r.ego[i].orientation), v.push_back(r.ego[i].velocity), a.push_back(r.ego[i].acceleration);
          steer.push_back(i < r.ego_steering.size() ? r.ego_steering[i] : 0.0);
        }
        nb::dict d;
        d["time_step"] = owned(std::move(t)), d["x"] = owned(std::move(x)), d["y"] = owned(std::move(y));
        d["orientation"] = owned(std::move(o)), d["velocity"] = owned(std::move(v));
        d["acceleration"] = owned(std::move(a)), d["steering_angle"] = owned(std::move(steer));
        return d;
      }, "dict of arrays, one entry per step from the initial state")
      .def_prop_ro("cycles", [](const SimulationResult& r) {
        std::vector<std::int64_t> step, trajectories, feasible, checked, rejected_collision, rejected_road;
        std::vector<double> total, kernel, obstacles, predictions, order, funnel, target, braking;
        std::vector<std::uint8_t> continued, goal_reaching, relaxed;
        std::array<std::vector<std::int64_t>, soa::kNumChecks> infeasible;
        nb::list outcome, reason;
        for (const auto& c : r.cycles) {
          for (std::size_t k = 0; k < soa::kNumChecks; ++k)
            infeasible[k].push_back(static_cast<std::int64_t>(c.infeasible_by_check[k]));
          continued.push_back(c.continued_plan ? 1 : 0), braking.push_back(c.emergency_braking);
          goal_reaching.push_back(c.goal_reaching ? 1 : 0), relaxed.push_back(c.kinematics_relaxed ? 1 : 0);
          trajectories.push_back(static_cast<std::int64_t>(c.trajectories));
          feasible.push_back(static_cast<std::int64_t>(c.feasible));
          checked.push_back(static_cast<std::int64_t>(c.checked));
          rejected_collision.push_back(static_cast<std::int64_t>(c.rejected_collision));
          rejected_road.push_back(static_cast<std::int64_t>(c.rejected_road));
          step.push_back(c.step), total.push_back(c.total_ms), kernel.push_back(c.kernel_ms);
          obstacles.push_back(c.obstacles_ms), predictions.push_back(c.predictions_ms);
          order.push_back(c.order_ms), funnel.push_back(c.funnel_ms);
          target.push_back(c.target_speed), outcome.append(std::string(planner::outcome_name(c.outcome)));
          reason.append(std::string(planner::speed_reason_name(c.speed_reason)));
        }
        nb::dict d;
        d["step"] = owned(std::move(step)), d["total_ms"] = owned(std::move(total));
        d["kernel_ms"] = owned(std::move(kernel)), d["obstacles_ms"] = owned(std::move(obstacles));
        d["predictions_ms"] = owned(std::move(predictions));  // the part of obstacles_ms before the obstacle stage
        d["order_ms"] = owned(std::move(order)), d["funnel_ms"] = owned(std::move(funnel));
        d["target_speed"] = owned(std::move(target)), d["outcome"] = outcome, d["speed_reason"] = reason;
        d["continued_plan"] = owned(std::move(continued)), d["emergency_braking"] = owned(std::move(braking));
        d["trajectories"] = owned(std::move(trajectories)), d["feasible"] = owned(std::move(feasible));
        d["checked"] = owned(std::move(checked)), d["rejected_collision"] = owned(std::move(rejected_collision));
        d["rejected_road"] = owned(std::move(rejected_road));
        d["goal_reaching"] = owned(std::move(goal_reaching)), d["kinematics_relaxed"] = owned(std::move(relaxed));
        for (std::size_t k = 0; k < soa::kNumChecks; ++k)
          d[("infeasible_" + std::string(soa::check_name(static_cast<soa::Check>(k)))).c_str()] = owned(std::move(infeasible[k]));
        return d;
      }, "per planning cycle: step, outcome, speed reason (red_light_passed: a red light driven through that could not\n"
         "be stopped for), target speed, the stage times (ms), continued_plan (1: nothing sampled passed, the last\n"
         "plan's continuation did), emergency_braking (m/s^2 of the straight braking chosen, 0: none), goal_reaching\n"
         "(1: the choice meets the goal where the cheapest safe candidate did not), kinematics_relaxed (1: no feasible\n"
         "candidate was safe, the choice is a safe one that breaks a kinematic check) and the funnel's\n"
         "counts: trajectories sampled, feasible of them, checked candidates, rejected_collision and rejected_road of them; infeasible_<check>: the sampled\n"
         "trajectories that violate each kinematic check (CHECKS)")
      .def("solution_xml", [](const SimulationResult& r, const Scenario& s, planner::ElementId problem) {
        planner::SolutionTrajectory traj{problem, {}};
        for (std::size_t i = 0; i < r.ego.size(); ++i)
          traj.states.push_back({r.ego[i].time_step, r.ego[i].position.x, r.ego[i].position.y,
                                 i < r.ego_steering.size() ? r.ego_steering[i] : 0.0, r.ego[i].velocity, r.ego[i].orientation});
        double planning_s = 0.0;
        for (const auto& c : r.cycles) planning_s += 1e-3 * c.total_ms;
        return planner::write_solution(s, std::span(&traj, 1), "SM1", std::max(planning_s, 1e-6));
      }, nb::arg("scenario"), nb::arg("problem"),
         "The CommonRoad KS solution document of this run (meaningful with tracking: single_track).");

  m.def("simulate", [](const Scenario& scenario, std::optional<planner::ElementId> problem, nb::handle config,
                       nb::handle on_cycle, nb::handle predictor, nb::handle weight_adapter) {
    PlannerConfig cfg = config_from(config);
    const auto& pp = problem_of(scenario, problem);
    // The callables are borrowed: they are arguments of this call and outlive it. Each is entered with the GIL.
    if (!predictor.is_none()) {
      const double dt = scenario.dt;
      cfg.predictor = [predictor, dt](const Scenario&, int step, std::size_t points) {
        return call_predictor(predictor, step, points, dt);
      };
    }
    if (!weight_adapter.is_none())
      cfg.weight_adapter = [weight_adapter](const planner::SituationFeatures& f, kernels::CostWeights& w) {
        call_adapter(weight_adapter, f, w);
      };
    planner::CycleObserver observer;
    if (!on_cycle.is_none())
      observer = [on_cycle](const planner::CycleView& c) {
        nb::gil_scoped_acquire gil;
        on_cycle(cycle_dict(c));
      };
    nb::gil_scoped_release release;
    return planner::simulate(scenario, pp, cfg, observer);
  }, nb::arg("scenario"), nb::arg("problem") = nb::none(), nb::arg("config") = nb::none(),
     nb::arg("on_cycle") = nb::none(), nb::arg("predictor") = nb::none(), nb::arg("weight_adapter") = nb::none(),
     "Runs a planning problem (the first by default) in closed loop; the GIL is released between callbacks.\n"
     "on_cycle(dict): after every cycle, with the cycle's arrays (copies). predictor(step, points, dt) -> list of\n"
     "dicts (id, length, width, x, y, orientation, cov (points, 3); optional type, mass, valid) replaces the\n"
     "scenario-based prediction of the costs. weight_adapter(features, weights) -> dict or None changes the cycle's\n"
     "cost weights.");
}

}  // namespace fastfrenet::python
