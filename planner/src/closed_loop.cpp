#include "fastfrenet/planner/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/evaluate.hpp"
#include "fastfrenet/kernels/ordering.hpp"
#include "fastfrenet/planner/behavior.hpp"
#include "fastfrenet/planner/collision.hpp"
#include "fastfrenet/planner/curvilinear_frame.hpp"
#include "fastfrenet/planner/goal.hpp"
#include "fastfrenet/planner/road_boundary.hpp"
#include "fastfrenet/planner/routing.hpp"
#include "route_keeper.hpp"

namespace fastfrenet::planner {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

/// Whether `st` is inside some goal state's region, velocity and orientation; `when` says how its time step
/// relates to that goal's interval (-1 before, 0 inside, +1 after).
bool goal_region_reached(const PlanningProblem& p, const Scenario& s, const State& st, int& when) {
  bool found = false;
  when = 1;
  for (const GoalState& g : p.goals) {
    GoalState untimed = g;
    untimed.time_step.reset();
    if (!goal_state_reached(untimed, s, st)) continue;
    found = true;
    const int w = !g.time_step ? 0 : (st.time_step < g.time_step->lo ? -1 : (st.time_step > g.time_step->hi ? 1 : 0));
    if (w == 0 || (w < 0 && when != 0)) when = w;
  }
  return found;
}

/// Cruise: the route's (highest) speed limit; without one the default speed, or the initial speed where that is higher (the
/// traffic flow on unsigned highways). A goal faster than that raises it; a slower one is the behaviour planner's to
/// brake for on the way in (a parking goal of 0 m/s must not keep the ego standing). The cap is what the goal window
/// may ask for to arrive in time: the limit, or v_max without one.
std::pair<double, double> cruise_speeds(const Scenario& scenario, const PlanningProblem& problem, const Route& route,
                                        const PlannerConfig& cfg) {
  // The highest limit on the route: the behaviour planner keeps each lanelet's own limit where it applies.
  std::optional<double> speed_limit;
  for (ElementId id : route.lanelets)
    if (const auto l = scenario.speed_limit(std::span(&id, 1))) speed_limit = std::max(speed_limit.value_or(0.0), *l);
  double cruise = speed_limit.value_or(std::max(cfg.default_speed, problem.initial.velocity));
  if (!problem.goals.empty() && problem.goals.front().velocity) cruise = std::max(cruise, problem.goals.front().velocity->lo);
  cruise = std::min(cruise, cfg.vehicle.v_max);
  const double cap = std::clamp(speed_limit.value_or(cfg.vehicle.v_max), cruise, cfg.vehicle.v_max);
  return {cruise, cap};
}

/// The behaviour planner's lateral target as one more end offset (within the sampled range, unless one is
/// already within 5 cm of it).
void add_lateral_sample(SamplingGrid& grid, double d, const SamplingSettings& st) {
  d = std::clamp(d, st.d_min, st.d_max);
  if (std::none_of(grid.d1.begin(), grid.d1.end(), [&](double q) { return std::abs(q - d) < 0.05; }))
    grid.d1.insert(std::upper_bound(grid.d1.begin(), grid.d1.end(), d), d);
}

/// The ego itself may be listed among the dynamic obstacles (same initial time, position and heading): those ids
/// are left out of every check. Static obstacles are never skipped.
std::vector<ElementId> ego_duplicates(const Scenario& scenario, const PlanningProblem& problem) {
  std::vector<ElementId> skip;
  for (const Obstacle& o : scenario.obstacles)
    if (o.role == Obstacle::Role::dynamic_obstacle && o.initial && o.initial->time_step == problem.initial.time_step &&
        std::hypot(o.initial->position.x - problem.initial.position.x, o.initial->position.y - problem.initial.position.y) < 0.5 &&
        std::abs(std::remainder(o.initial->orientation - problem.initial.orientation, 2.0 * std::numbers::pi)) < 0.1)
      skip.push_back(o.id);
  return skip;
}

}  // namespace

std::string_view status_name(AgentStatus s) noexcept {
  switch (s) {
    case AgentStatus::running: return "running";
    case AgentStatus::goal_reached: return "goal_reached";
    case AgentStatus::goal_reached_faster: return "goal_reached_faster";
    case AgentStatus::goal_reached_out_of_time: return "goal_reached_out_of_time";
    case AgentStatus::missed_target: return "missed_target";
    case AgentStatus::time_limit: return "time_limit";
    case AgentStatus::collision: return "collision";
    case AgentStatus::off_road: return "off_road";
    case AgentStatus::error: return "error";
  }
  return "?";
}

PlannerConfig PlannerConfig::defaults() {
  PlannerConfig c;
  c.funnel.least_infeasible_fallback = true;  // users of the peer ask for it; the cycle records the outcome
  c.backend = {kernels::Precision::float32, kernels::best_isa()};
  // A lateral move below the low-velocity threshold spreads over 10 m at least: the quintic that takes a heading
  // offset of 0.15 rad back to the lane has d_sss ~ 36 * 0.15 / u1^2, and v d_sss stays within the curvature-rate
  // limit (0.155 1/(m s), vehicle type 2) up to 2 m/s only from u1 ~ 8.3 m on.
  c.sampling.low_velocity_min_arc_length = 10.0;
  c.sampling.low_velocity_end_in_arc_length = true;  // stopping trajectories: no curvature singularity at the stop
  c.sampling.a_max = c.vehicle.a_max;
  c.sampling.v_max = c.vehicle.v_max;
  c.evaluation.grid.dt = c.sampling.dt;
  c.evaluation.grid.points = static_cast<std::size_t>(std::lround(c.sampling.horizon / c.sampling.dt)) + 1;
  c.evaluation.limits = kinematic_limits(c.vehicle);
  using soa::CostTerm;
  c.evaluation.weights[CostTerm::lateral_jerk] = 0.2;
  c.evaluation.weights[CostTerm::longitudinal_jerk] = 0.2;
  c.evaluation.weights[CostTerm::distance_to_reference] = 5.0;
  c.evaluation.weights[CostTerm::velocity_offset] = 1.0;
  c.evaluation.weights[CostTerm::collision_probability] = 0.2;
  c.funnel.ego_half_length = 0.5 * c.vehicle.length;
  c.funnel.ego_half_width = 0.5 * c.vehicle.width;
  return c;
}

SimulationResult simulate(const Scenario& scenario, const PlanningProblem& problem, const PlannerConfig& given,
                          const CycleObserver& on_cycle) {
  if (given.level < 0 || given.level > 7) throw InvalidInput("planner: sampling level must be in 0..7");
  if (given.fallback_level < -1 || given.fallback_level > 7)
    throw InvalidInput("planner: fallback sampling level must be in 0..7, or -1 for none");
  if (given.replan_interval < 1) throw InvalidInput("planner: replan_interval must be >= 1 step");
  if (std::abs(given.evaluation.grid.dt - given.sampling.dt) > 1e-12 ||
      given.evaluation.grid.points != static_cast<std::size_t>(std::lround(given.sampling.horizon / given.sampling.dt)) + 1)
    throw InvalidInput("planner: the evaluation grid must match the sampling (dt, horizon / dt + 1 points)");
  // The planner's time step follows the scenario's (predictions and judging are per scenario step), the horizon
  // stays.
  PlannerConfig cfg = given;
  if (std::isfinite(scenario.dt) && scenario.dt > 0.0 && std::abs(scenario.dt - cfg.sampling.dt) > 1e-9) {
    const auto steps = static_cast<std::size_t>(std::lround(cfg.sampling.horizon / scenario.dt)) + 1;
    if (steps >= 2 && steps <= kernels::kMaxPoints) {
      cfg.sampling.dt = cfg.evaluation.grid.dt = scenario.dt;
      cfg.evaluation.grid.points = steps;
    }
  }
  const std::size_t points = cfg.evaluation.grid.points;
  SimulationResult result;
  std::optional<RouteKeeper> keeper;  // the route followed, its frame and behaviour planner
  auto stop = [&](AgentStatus status, std::string message, bool scenario_side = false) {
    result.status = status;
    result.message = std::move(message);
    result.scenario_side = scenario_side;
    if (keeper) result.route_replans = keeper->replans(), result.route_switches = keeper->switches();
    if (result.ego.empty()) {  // ended before the first cycle: the initial state is the whole run
      result.ego.push_back(problem.initial);
      result.ego_curvature.push_back(0.0);
      result.final_step = problem.initial.time_step;
    }
    return result;
  };
  if (std::abs(scenario.dt - cfg.sampling.dt) > 1e-9)
    return stop(AgentStatus::error, "scenario time step " + std::to_string(scenario.dt) +
                                        " s differs from the planner's " + std::to_string(cfg.sampling.dt) + " s");
  // Preprocessing: route, reference path, frame, road.
  if (!goal_on_road(problem, scenario))
    return stop(AgentStatus::error, "the goal region lies outside the lanelet network (reaching it leaves the road)", true);
  std::optional<Route> route = plan_route(scenario, problem);
  if (!route || route->centre_line.size() < 2)
    return stop(AgentStatus::error, "no route from the initial state to a goal", true);
  std::optional<RoadBoundary> road;
  try {
    road.emplace(RoadBoundary::from_scenario(scenario));
  } catch (const InvalidInput& e) {
    return stop(AgentStatus::error, std::string("preprocessing: ") + e.what());
  }
  const auto [cruise, cap] = cruise_speeds(scenario, problem, *route, cfg);
  const int limit = std::min(!problem.goals.empty() && problem.goals.front().time_step
                                 ? static_cast<int>(cfg.time_limit_factor * problem.goals.front().time_step->hi)
                                 : problem.initial.time_step + cfg.max_steps,
                             problem.initial.time_step + cfg.max_steps);
  const std::vector<ElementId> skip = ego_duplicates(scenario, problem);
  // The route's frame and behaviour planner; re-planning when the ego leaves the route (a lane change the route did
  // not plan) or the frame cannot hold its state, and the lane choice, keep the cruise speed.
  try {
    keeper.emplace(scenario, problem, cfg, std::move(*route), cruise, cap, skip);
  } catch (const InvalidInput& e) {
    return stop(AgentStatus::error, std::string("preprocessing: ") + e.what());
  }

  kernels::EvaluationSettings settings = cfg.evaluation;
  settings.weights.desired_velocity = cruise;
  FunnelSettings fs = cfg.funnel;
  fs.ego_half_length = 0.5 * cfg.vehicle.length, fs.ego_half_width = 0.5 * cfg.vehicle.width;
  const kernels::ObstacleCostSettings cs{.ego_half_length = fs.ego_half_length, .ego_half_width = fs.ego_half_width};
  kernels::Executor executor(1);
  kernels::OrderingWorkspace ws;
  // A cycle's evaluated batch: the sampled level's, and the finer fallback level's when that one runs (both kept
  // across cycles, so neither allocates once warm).
  struct Evaluated {
    soa::TrajectoryBatch batch;
    std::vector<std::uint32_t> order;
    std::vector<kernels::ScreenVerdict> verdicts;
    FunnelResult funnel;
  };
  Evaluated primary, finer;

  CartesianState ego{problem.initial.position.x, problem.initial.position.y, problem.initial.orientation,
                     std::max(0.0, problem.initial.velocity), problem.initial.acceleration,
                     problem.initial.velocity > 0.1 ? problem.initial.yaw_rate / problem.initial.velocity : 0.0};
  std::optional<double> s_hint;
  std::optional<std::vector<CartesianState>> plan;  // the last chosen trajectory, one state per point
  std::size_t since_plan = 0;                       // steps followed since it was planned
  double steering = std::atan(cfg.vehicle.wheelbase() * ego.curvature);
  for (int k = problem.initial.time_step;; ++k) {
    State st;
    st.time_step = k, st.position = {ego.x, ego.y}, st.orientation = ego.heading, st.velocity = ego.velocity;
    st.acceleration = ego.acceleration;
    result.ego.push_back(st);
    result.ego_curvature.push_back(ego.curvature);
    result.final_step = k;
    const bool at_start = k == problem.initial.time_step;  // what fails here is the scenario's initial state
    // Judge the state reached (the initial one included).
    const std::vector<double> px{ego.x}, py{ego.y}, ph{ego.heading};
    const PoseSequence pose{px, py, ph, fs.ego_half_length, fs.ego_half_width};
    if (const auto hit = CollisionChecker::from_scenario(scenario, k, 1, skip).first_collision(pose))
      return stop(AgentStatus::collision, "step " + std::to_string(k) + ": collision with obstacle " + std::to_string(hit->obstacle) +
                                              (at_start ? " (the initial state overlaps it)" : ""), at_start);
    if (road->first_violation(pose))
      return stop(AgentStatus::off_road, "step " + std::to_string(k) + ": off the road" + (at_start ? " (the initial state is)" : ""), at_start);
    int when = 0;  // the initial state is not judged against the goal (T-1 scenarios often start inside it)
    if (k > problem.initial.time_step && goal_region_reached(problem, scenario, st, when))
      return stop(when == 0 ? AgentStatus::goal_reached
                            : (when < 0 ? AgentStatus::goal_reached_faster : AgentStatus::goal_reached_out_of_time),
                  "step " + std::to_string(k));
    if (k > limit) return stop(AgentStatus::time_limit, "step " + std::to_string(k) + " > " + std::to_string(limit));

    kernels::FrenetState x0;
    try {
      x0 = s_hint ? keeper->frame().to_frenet(ego, *s_hint) : keeper->frame().to_frenet(ego);
    } catch (const InvalidInput& e) {
      bool recovered = false;
      if (keeper->replan(st, ego)) {
        try {
          x0 = keeper->frame().to_frenet(ego);
          recovered = true;
        } catch (const InvalidInput&) {
        }
      }
      if (!recovered)
        return stop(AgentStatus::error, "step " + std::to_string(k) + ": " + e.what() + (at_start ? " (the initial state)" : ""), at_start);
      plan.reset();  // the last plan belongs to the old frame
    }
    // Left the route sideways (more than a lane from the reference and on none of the route's lanelets): re-plan
    // it from here, at planning cycles only.
    const bool cycle_due = !plan || since_plan >= static_cast<std::size_t>(cfg.replan_interval) || since_plan + 1 >= plan->size();
    if (cycle_due && std::abs(x0.d) > cfg.route_replan_offset) {
      const auto under = lanelets_at(scenario, st.position);
      const auto& lanelets = keeper->route().lanelets;
      const bool on_route = std::any_of(under.begin(), under.end(), [&](ElementId id) {
        return std::find(lanelets.begin(), lanelets.end(), id) != lanelets.end();
      });
      if (!under.empty() && !on_route && keeper->replan(st, ego)) {
        try {
          x0 = keeper->frame().to_frenet(ego);
        } catch (const InvalidInput& e) {
          return stop(AgentStatus::error, "step " + std::to_string(k) + ": after re-planning the route: " + e.what());
        }
      }
    }
    if (x0.s > keeper->frame().path_end())
      return stop(AgentStatus::missed_target, "step " + std::to_string(k) + ": past the end of the route" + (at_start ? " (the initial state is)" : ""), at_start);
    s_hint = x0.s;

    // A planning cycle every replan_interval steps (and whenever the last plan is used up).
    if (cycle_due || !plan) {
      CycleRecord rec;
      rec.step = k;
      const auto t0 = Clock::now();
      SpeedDecision speed = keeper->behavior().decide(k, x0);
      if (keeper->choose(k, st, ego, x0, speed)) s_hint = x0.s;
      settings.weights.desired_velocity = speed.target;
      settings.weights.desired_offset = speed.lateral_target.value_or(0.0);
      rec.target_speed = speed.target, rec.speed_reason = speed.reason, rec.leader = speed.leader;
      rec.lateral_target = speed.lateral_target;
      std::vector<PredictedObstacle> others;
      Evaluated* chosen = &primary;
      try {
        settings.limits = kinematic_limits(cfg.vehicle, ego.curvature);
        // Predictions and the checker first: the kernel and the obstacle stage may then run as one pass.
        const auto t1 = Clock::now();
        const auto predictions = predict_from_scenario(scenario, k, points, cfg.uncertainty);
        for (const auto& p : predictions)
          if (std::find(skip.begin(), skip.end(), p.id) == skip.end()) others.push_back(p);
        const kernels::ObstacleSteps table = to_obstacle_steps(others, points);
        const CollisionChecker checker = CollisionChecker::from_scenario(scenario, k, points, skip);
        rec.obstacles_ms = ms_since(t1);
        rec.kernel_ms = ms_since(t0) - rec.obstacles_ms;  // the behaviour decision
        // One sampling level through the kernel, the obstacle stage, the ordering and the funnel.
        auto run_level = [&](int level, Evaluated& e) {
          const auto t_sample = Clock::now();
          SamplingGrid grid = reference_grid(level, x0, cfg.sampling);
          if (speed.lateral_target) add_lateral_sample(grid, *speed.lateral_target, cfg.sampling);
          fill_batch(grid, x0, cfg.sampling, e.batch);
          if (cfg.batch_stage) {
            cfg.batch_stage(e.batch, keeper->frame().view(), settings, table, cs, checker.screen_disks(), e.verdicts);
            rec.kernel_ms += ms_since(t_sample);
          } else {
            kernels::evaluate(e.batch, keeper->frame().view(), settings, cfg.backend, &executor);
            rec.kernel_ms += ms_since(t_sample);
            const auto t_obst = Clock::now();
            kernels::evaluate_obstacle_costs(e.batch, keeper->frame().view(), settings, table, cs, cfg.backend,
                                             &executor, &checker.screen_disks(), &e.verdicts);
            rec.obstacles_ms += ms_since(t_obst);
          }
          const auto t2 = Clock::now();
          kernels::order_trajectories(e.batch, e.order, &executor, &ws);
          rec.order_ms += ms_since(t2);
          const FunnelWorld world{&checker, &*road, &table, &others, &e.verdicts};
          e.funnel = run_funnel(e.batch, e.order, keeper->frame().view(), settings, cfg.backend, world, fs);
          rec.funnel_ms += e.funnel.stats.total_ms;
        };
        run_level(cfg.level, primary);
        // Nothing passed the funnel: look again with the finer grid, and keep what it finds if that is better
        // (an optimal trajectory where the coarse grid had only an emergency one, or a feasible one for none).
        if (primary.funnel.outcome != FunnelOutcome::optimal && cfg.fallback_level > cfg.level) {
          run_level(cfg.fallback_level, finer);
          rec.finer_sampling = true;
          if (static_cast<int>(finer.funnel.outcome) < static_cast<int>(primary.funnel.outcome)) chosen = &finer;
        }
      } catch (const InvalidInput& e) {
        return stop(AgentStatus::error, "step " + std::to_string(k) + ": " + e.what());
      }
      const FunnelResult& fr = chosen->funnel;
      const soa::TrajectoryBatch& batch = chosen->batch;
      rec.outcome = fr.outcome;
      rec.trajectories = batch.trajectory_count, rec.feasible = fr.stats.feasible, rec.checked = fr.stats.checked;
      rec.total_ms = ms_since(t0);
      if (fr.outcome == FunnelOutcome::no_solution || fr.states.size() == 0) {
        result.cycles.push_back(rec);
        return stop(AgentStatus::error, "step " + std::to_string(k) + ": no kinematically feasible trajectory");
      }
      using Q = soa::PointQuantity;
      plan.emplace(fr.states.points());
      for (std::size_t j = 0; j < plan->size(); ++j)
        (*plan)[j] = {fr.states.value(Q::x, 0, j), fr.states.value(Q::y, 0, j), fr.states.value(Q::heading, 0, j),
                      fr.states.value(Q::velocity, 0, j), fr.states.value(Q::acceleration, 0, j),
                      fr.states.value(Q::curvature, 0, j)};
      since_plan = 0;
      if (on_cycle) on_cycle(CycleView{rec, st, chosen->batch, chosen->order, fr, keeper->frame(), settings, cfg.backend, others});
      result.cycles.push_back(rec);
    }
    // Follow the plan for one step.
    const CartesianState& now = (*plan)[since_plan];
    const CartesianState& next = (*plan)[since_plan + 1];
    ++since_plan;
    if (cfg.tracking == PlannerConfig::Tracking::perfect) {
      ego = next;
      ego.velocity = std::max(0.0, ego.velocity);
    } else {
      const double L = cfg.vehicle.wheelbase();
      const SingleTrackState q = single_track_step({ego.x, ego.y, ego.heading, ego.velocity, steering},
                                                   std::atan(L * now.curvature), now.acceleration, scenario.dt, cfg.vehicle);
      steering = q.steering;
      ego = {q.x, q.y, q.heading, q.velocity, now.acceleration, std::tan(q.steering) / L};
    }
  }
}

}  // namespace fastfrenet::planner
