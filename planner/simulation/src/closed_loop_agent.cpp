#include "closed_loop_agent.hpp"
#include "fastfrenet/simulation/goal_reaching.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "fastfrenet/frame/curvilinear_frame.hpp"
#include "fastfrenet/funnel/collision.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/scenario/goal.hpp"
#include "fastfrenet/scenario/routing.hpp"

namespace fastfrenet::planner {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }
std::string at_step(int k) { return "step " + std::to_string(k); }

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

/// Whether the position alone of some goal state holds (the ego is inside its region).
bool goal_position_reached(const PlanningProblem& p, const Scenario& s, const State& st) {
  for (GoalState g : p.goals) {
    g.time_step.reset(), g.velocity.reset(), g.orientation.reset();
    if (goal_state_reached(g, s, st)) return true;
  }
  return false;
}

/// Cruise: the route's (highest) speed limit; without one the default speed, or the initial speed where that is higher (the
/// traffic flow on unsigned highways). Where only some route lanelets carry a limit the others are unlimited: the
/// higher of the two (the behaviour planner keeps each signed lanelet's limit where it applies; taking the one
/// sign's 10 km/h for the whole route had DEU_Lohmar-38_1 crawl towards a goal 200 m away). A goal faster than
/// that raises it; a slower one is the behaviour planner's to brake for on the way in (a parking goal of 0 m/s must
/// not keep the ego standing). The cap is what the goal window may ask for to arrive in time: the limit where every
/// route lanelet has one, else v_max.
std::pair<double, double> cruise_speeds(const Scenario& scenario, const PlanningProblem& problem, const Route& route,
                                        const PlannerConfig& cfg) {
  std::optional<double> speed_limit;
  bool unsigned_lanelet = false;
  for (ElementId id : route.lanelets) {
    if (const auto l = scenario.speed_limit(std::span(&id, 1)))
      speed_limit = std::max(speed_limit.value_or(0.0), *l);
    else
      unsigned_lanelet = true;
  }
  const double unlimited = std::max(cfg.default_speed, problem.initial.velocity);
  double cruise = speed_limit ? (unsigned_lanelet ? std::max(*speed_limit, unlimited) : *speed_limit) : unlimited;
  if (!problem.goals.empty() && problem.goals.front().velocity) cruise = std::max(cruise, problem.goals.front().velocity->lo);
  cruise = std::min(cruise, cfg.vehicle.v_max);
  const double cap = std::clamp(speed_limit && !unsigned_lanelet ? *speed_limit : cfg.vehicle.v_max, cruise, cfg.vehicle.v_max);
  return {cruise, cap};
}

/// The behaviour planner's lateral target as one more end offset (within the sampled range, unless one is
/// already within 5 cm of it).
void add_lateral_sample(SamplingGrid& grid, double d, const SamplingSettings& st) {
  d = std::clamp(d, st.d_min, st.d_max);
  if (std::none_of(grid.d1.begin(), grid.d1.end(), [&](double q) { return std::abs(q - d) < 0.05; }))
    grid.d1.insert(std::upper_bound(grid.d1.begin(), grid.d1.end(), d), d);
}

/// A wall 1 m deep and 12 m wide across the reference path, its near face at arc length s, at every step.
PredictedObstacle stop_wall(const CurvilinearFrame& frame, double s, std::size_t points) {
  PredictedObstacle wall;
  wall.id = -1, wall.type = "stop_line", wall.length = 1.0, wall.width = 12.0;
  const double centre = std::clamp(s + 0.5, frame.s_min(), frame.s_max());
  const CartesianState at = frame.to_cartesian(kernels::FrenetState{.s = centre});
  PredictedState st;
  st.position = {at.x, at.y}, st.orientation = at.heading;
  wall.states.assign(points, st);
  return wall;
}

/// The situation features of one cycle (weight_adaptation.hpp), from the ego, the behaviour decision and the
/// predictions of the other road users (phantoms only counted).
SituationFeatures situation(const CartesianState& ego, const kernels::FrenetState& x0, const SpeedDecision& speed,
                            const std::vector<PredictedObstacle>& others, std::size_t phantoms, bool last_optimal,
                            const VehicleParameters& vehicle, double dt) {
  using F = SituationFeatures;
  SituationFeatures f;
  auto set = [&](F::Index i, double v) { f.values[i] = std::clamp(v, -1.0, 1.0); };
  set(F::ego_speed, ego.velocity / vehicle.v_max);
  set(F::target_speed, speed.target / vehicle.v_max);
  set(F::ego_acceleration, ego.acceleration / vehicle.a_max);
  set(F::lateral_offset, x0.d / 3.5);
  set(F::leader_gap, speed.leader ? speed.gap / 50.0 : 1.0);
  double nearest = std::numeric_limits<double>::infinity(), near = 0.0;
  for (const PredictedObstacle& o : others) {
    if (o.states.empty() || !o.states[0]) continue;
    const double dist = std::hypot(o.states[0]->position.x - ego.x, o.states[0]->position.y - ego.y);
    nearest = std::min(nearest, dist);
    near += dist < 30.0 ? 1.0 : 0.0;
    if (speed.leader && o.id == *speed.leader && o.states.size() > 1 && o.states[1]) {
      const double v = std::hypot(o.states[1]->position.x - o.states[0]->position.x,
                                  o.states[1]->position.y - o.states[0]->position.y) / dt;
      set(F::closing_speed, (ego.velocity - v) / 10.0);
    }
  }
  set(F::nearest_obstacle, std::isfinite(nearest) ? nearest / 50.0 : 1.0);
  set(F::obstacles_near, near / 10.0);
  set(F::phantoms, static_cast<double>(phantoms) / 5.0);
  set(F::last_optimal, last_optimal ? 1.0 : 0.0);
  return f;
}

}  // namespace

std::vector<ElementId> ego_duplicates(const Scenario& scenario, const PlanningProblem& problem) {
  std::vector<ElementId> skip;
  for (const Obstacle& o : scenario.obstacles)
    if (o.role == Obstacle::Role::dynamic_obstacle && o.initial && o.initial->time_step == problem.initial.time_step &&
        std::hypot(o.initial->position.x - problem.initial.position.x, o.initial->position.y - problem.initial.position.y) < 0.5 &&
        std::abs(std::remainder(o.initial->orientation - problem.initial.orientation, 2.0 * std::numbers::pi)) < 0.1)
      skip.push_back(o.id);
  return skip;
}

ClosedLoopAgent::ClosedLoopAgent(const Scenario& scenario, const PlanningProblem& problem, const PlannerConfig& given,
                                 std::span<const ElementId> skip)
    : scenario_(&scenario), problem_(&problem), goal_problem_(with_lanelet_outlines(problem, scenario)), cfg_(given) {
  if (given.level < 0 || given.level > 7) throw InvalidInput("planner: sampling level must be in 0..7");
  if (given.fallback_level < -1 || given.fallback_level > 7)
    throw InvalidInput("planner: fallback sampling level must be in 0..7, or -1 for none");
  if (given.replan_interval < 1) throw InvalidInput("planner: replan_interval must be >= 1 step");
  if (!(given.emergency_deceleration >= 0.0 && given.emergency_deceleration <= 30.0))
    throw InvalidInput("planner: emergency_deceleration must be in [0, 30] m/s^2 (0: off), got " +
                       std::to_string(given.emergency_deceleration));
  if (given.occlusion.enabled) validate(given.occlusion);
  if (std::abs(given.evaluation.grid.dt - given.sampling.dt) > 1e-12 ||
      given.evaluation.grid.points != static_cast<std::size_t>(std::lround(given.sampling.horizon / given.sampling.dt)) + 1)
    throw InvalidInput("planner: the evaluation grid must match the sampling (dt, horizon / dt + 1 points)");
  // The planner's time step follows the scenario's (predictions and judging are per scenario step), the horizon
  // stays.
  if (std::isfinite(scenario.dt) && scenario.dt > 0.0 && std::abs(scenario.dt - cfg_.sampling.dt) > 1e-9) {
    const auto steps = static_cast<std::size_t>(std::lround(cfg_.sampling.horizon / scenario.dt)) + 1;
    if (steps >= 2 && steps <= kernels::kMaxPoints) {
      cfg_.sampling.dt = cfg_.evaluation.grid.dt = scenario.dt;
      cfg_.evaluation.grid.points = steps;
    }
  }
  k_ = problem.initial.time_step;
  ego_ = {problem.initial.position.x, problem.initial.position.y, problem.initial.orientation,
          std::max(0.0, problem.initial.velocity), problem.initial.acceleration,
          problem.initial.velocity > 0.1 ? problem.initial.yaw_rate / problem.initial.velocity : 0.0};
  body_ = {ego_.x, ego_.y, ego_.heading, ego_.velocity, steering_for_centre_curvature(ego_.curvature, cfg_.vehicle)};
  if (cfg_.tracking == PlannerConfig::Tracking::single_track) ego_.heading += centre_sideslip(body_.steering, cfg_.vehicle);
  if (std::abs(scenario.dt - cfg_.sampling.dt) > 1e-9) {
    stop(AgentStatus::error, "scenario time step " + std::to_string(scenario.dt) + " s differs from the planner's " +
                                 std::to_string(cfg_.sampling.dt) + " s");
    return;
  }
  // Preprocessing: route, reference path, frame, road. A goal nothing can meet is the scenario's, not a time limit.
  if (const auto why = unreachable_goal(problem, cfg_.vehicle.v_max)) {
    stop(AgentStatus::error, *why, true);
    return;
  }
  if (!goal_on_road(problem, scenario)) {
    stop(AgentStatus::error, "the goal region lies outside the lanelet network (reaching it leaves the road)", true);
    return;
  }
  std::optional<Route> route = plan_route(scenario, problem, route_options(cfg_, problem.initial.velocity));
  if (!route || route->centre_line.size() < 2) {
    stop(AgentStatus::error, "no route from the initial state to a goal", true);
    return;
  }
  try {
    road_.emplace(RoadBoundary::from_scenario(scenario));
    occupancy_.emplace(scenario);
  } catch (const InvalidInput& e) {
    stop(AgentStatus::error, std::string("preprocessing: ") + e.what());
    return;
  }
  const auto [cruise, cap] = cruise_speeds(scenario, problem, *route, cfg_);
  // In double first: the factor times a goal step of up to 1e9 does not fit an int.
  const double hard_cap = static_cast<double>(problem.initial.time_step) + cfg_.max_steps;
  const double by_goal = !problem.goals.empty() && problem.goals.front().time_step
                             ? std::floor(cfg_.time_limit_factor * problem.goals.front().time_step->hi)
                             : hard_cap;
  limit_ = static_cast<int>(std::min(by_goal, hard_cap));
  skip_ = ego_duplicates(scenario, problem);
  // A copy of the ego among the obstacles (same initial time, pose): CommonRoad's checker counts it as a collision
  // at the first step, so no solution of this problem can be valid. Scenario-side, unless the caller replaces that
  // recording (the multi-agent simulation's own ego copy).
  for (ElementId id : skip_)
    if (std::find(skip.begin(), skip.end(), id) == skip.end()) {
      stop(AgentStatus::collision, "step " + std::to_string(problem.initial.time_step) + ": obstacle " +
                                       std::to_string(id) + " is a copy of the ego at its initial state (CommonRoad's "
                                       "check counts it as a collision)", true);
      return;
    }
  for (ElementId id : skip)
    if (std::find(skip_.begin(), skip_.end(), id) == skip_.end()) skip_.push_back(id);
  // Predicting from the present, the recorded drives' future is unseen: the funnel checks their predictions.
  if (cfg_.prediction == PredictionSource::present) {
    for (const Obstacle& o : scenario.obstacles)
      if (o.role == Obstacle::Role::dynamic_obstacle && o.prediction == Obstacle::Prediction::trajectory &&
          std::find(skip_.begin(), skip_.end(), o.id) == skip_.end())
        unseen_drives_.push_back(o.id);
    checker_skip_ = skip_;
    checker_skip_.insert(checker_skip_.end(), unseen_drives_.begin(), unseen_drives_.end());
  }
  // The route's frame and behaviour planner; re-planning when the ego leaves the route (a lane change the route did
  // not plan) or the frame cannot hold its state, and the lane choice, keep the cruise speed.
  try {
    keeper_.emplace(scenario, problem, cfg_, std::move(*route), cruise, cap, skip_, &*road_);
  } catch (const InvalidInput& e) {
    stop(AgentStatus::error, std::string("preprocessing: ") + e.what());
    return;
  }
  settings_ = cfg_.evaluation;
  settings_.weights.desired_velocity = cruise;
  funnel_settings_ = cfg_.funnel;
  funnel_settings_.ego_half_length = 0.5 * cfg_.vehicle.length, funnel_settings_.ego_half_width = 0.5 * cfg_.vehicle.width;
  // The KS vehicle's body turns less than the centre's course: the exact checks place its box as CommonRoad does.
  cost_settings_ = {.ego_half_length = funnel_settings_.ego_half_length, .ego_half_width = funnel_settings_.ego_half_width};
  if (cfg_.tracking == PlannerConfig::Tracking::single_track) {
    funnel_settings_.rear_axle_offset = cfg_.vehicle.b;
    funnel_settings_.road_margin = kTrackingRoadMargin;
  }
}

std::span<const CartesianState> ClosedLoopAgent::plan_ahead() const noexcept {
  if (!plan_ || since_plan_ >= plan_->size()) return {};
  return std::span<const CartesianState>(*plan_).subspan(since_plan_);
}

void ClosedLoopAgent::stop(AgentStatus status, std::string message, bool scenario_side) {
  result_.status = status;
  result_.message = std::move(message);
  result_.scenario_side = scenario_side;
  if (keeper_) result_.route_replans = keeper_->replans(), result_.route_switches = keeper_->switches();
  if (result_.ego.empty()) {  // ended before the first cycle: the initial state is the whole run
    result_.ego.push_back(problem_->initial);
    result_.ego_curvature.push_back(0.0);
    result_.ego_steering.push_back(0.0);
    result_.final_step = problem_->initial.time_step;
  }
}

void ClosedLoopAgent::step(std::span<const Peer> peers, const CycleObserver& on_cycle) {
  if (!running()) return;
  const int k = k_;
  const Scenario& scenario = *scenario_;
  State st;
  // The state as CommonRoad sees it: the body's heading and, with the KS model, its (rear-axle) speed; the
  // planner plans the centre's course and speed (ego_), which differ by the sideslip.
  const bool ks = cfg_.tracking == PlannerConfig::Tracking::single_track;
  const double heading = ks ? body_.heading : ego_.heading;
  st.time_step = k, st.position = {ego_.x, ego_.y}, st.orientation = heading;
  st.velocity = ks ? body_.velocity : ego_.velocity;
  st.acceleration = ego_.acceleration;
  result_.ego.push_back(st);
  result_.ego_curvature.push_back(ego_.curvature);
  result_.ego_steering.push_back(ks ? body_.steering : steering_for_centre_curvature(ego_.curvature, cfg_.vehicle));
  result_.final_step = k;
  const bool at_start = k == problem_->initial.time_step;  // what fails here is the scenario's initial state
  // Judge the state reached (the initial one included).
  const std::vector<double> px{ego_.x}, py{ego_.y}, ph{heading};
  const PoseSequence pose{px, py, ph, 0.5 * cfg_.vehicle.length, 0.5 * cfg_.vehicle.width};
  CollisionChecker now = occupancy_ ? CollisionChecker::from_scenario(scenario, k, 1, skip_, *occupancy_)
                                    : CollisionChecker::from_scenario(scenario, k, 1, skip_);
  if (!peers.empty()) {  // the peers as they are now
    for (const Peer& p : peers) now.add_prediction(p.prediction);
    now.finalize();
  }
  if (const auto hit = now.first_collision(pose)) {
    const bool peer = std::any_of(peers.begin(), peers.end(), [&](const Peer& p) { return p.prediction.id == hit->obstacle; });
    return stop(AgentStatus::collision, at_step(k) + ": collision with " + (peer ? "agent " : "obstacle ") +
                                            std::to_string(hit->obstacle) + (at_start ? " (the initial state overlaps it)" : ""),
                at_start);
  }
  if (road_->first_violation(pose))
    return stop(AgentStatus::off_road, at_step(k) + ": off the road" + (at_start ? " (the initial state is)" : ""), at_start);
  // The goal (the initial state is not judged against it: T-1 scenarios often start inside it). A run ends at the
  // first state that meets every condition of a goal state, its time included (CommonRoad's definition); inside a
  // goal's region, orientation and velocity before its time interval it goes on (the behaviour planner waits
  // there), and it ends early or late only where an arrival inside the interval is no longer possible: after it,
  // or on leaving the region it entered too early.
  int when = 0;
  if (!at_start) {
    if (goal_region_reached(*problem_, scenario, st, when)) {
      if (when == 0) return stop(AgentStatus::goal_reached, at_step(k));
      if (when > 0)
        return stop(AgentStatus::goal_reached_out_of_time,
                    at_step(k) + ": in the goal region after its time interval (arrival in time is no longer possible)");
      if (!early_since_) early_since_ = k;
    } else if (early_since_ && !goal_position_reached(*problem_, scenario, st)) {
      return stop(AgentStatus::goal_reached_faster, at_step(k) + ": left the goal region, entered at step " +
                                                        std::to_string(*early_since_) + " before its time interval");
    }
  }
  if (k > limit_) return stop(AgentStatus::time_limit, at_step(k) + " > " + std::to_string(limit_));

  kernels::FrenetState x0;
  try {
    x0 = s_hint_ ? keeper_->frame().to_frenet(ego_, *s_hint_) : keeper_->frame().to_frenet(ego_);
  } catch (const InvalidInput& e) {
    bool recovered = false;
    if (keeper_->replan(st, ego_)) {
      try {
        x0 = keeper_->frame().to_frenet(ego_);
        recovered = true;
      } catch (const InvalidInput&) {
      }
    }
    if (!recovered) return stop(AgentStatus::error, at_step(k) + ": " + e.what() + (at_start ? " (the initial state)" : ""), at_start);
    plan_.reset();  // the last plan belongs to the old frame
  }
  // Left the route sideways (more than a lane from the reference and on none of the route's lanelets): re-plan
  // it from here, at planning cycles only.
  const bool cycle_due = !plan_ || since_plan_ >= static_cast<std::size_t>(cfg_.replan_interval) || since_plan_ + 1 >= plan_->size();
  if (cycle_due && std::abs(x0.d) > cfg_.route_replan_offset) {
    const auto under = lanelets_at(scenario, st.position);
    const auto& lanelets = keeper_->route().lanelets;
    const bool on_route = std::any_of(under.begin(), under.end(), [&](ElementId id) {
      return std::find(lanelets.begin(), lanelets.end(), id) != lanelets.end();
    });
    if (!under.empty() && !on_route && keeper_->replan(st, ego_)) {
      try {
        x0 = keeper_->frame().to_frenet(ego_);
      } catch (const InvalidInput& e) {
        return stop(AgentStatus::error, at_step(k) + ": after re-planning the route: " + e.what());
      }
    }
  }
  if (x0.s > keeper_->frame().path_end())
    return stop(AgentStatus::missed_target, at_step(k) + ": past the end of the route" + (at_start ? " (the initial state is)" : ""), at_start);
  s_hint_ = x0.s;

  // A planning cycle every replan_interval steps (and whenever the last plan is used up).
  if ((cycle_due || !plan_) && !cycle(st, x0, peers, on_cycle)) return;
  // Follow the plan for one step.
  const CartesianState& next = (*plan_)[since_plan_ + 1];
  ++since_plan_;
  if (cfg_.tracking == PlannerConfig::Tracking::perfect) {
    ego_ = next;
    ego_.velocity = std::max(0.0, ego_.velocity);
  } else {
    // CommonRoad's KS model at the rear axle: steering towards the angle whose circle has the plan's next
    // curvature at the centre, the acceleration that reaches the plan's next speed. Its states are the ones a KS
    // solution file holds; the next cycle plans from the centre's course, speed and path curvature.
    // (single_track_step keeps the steering inside the friction circle: an emergency plan may ask for more.)
    const VehicleParameters& v = cfg_.vehicle;
    const double steering_target = steering_for_centre_curvature(next.curvature, v);
    const double rear_speed_target = next.velocity * std::cos(centre_sideslip(steering_target, v));
    const SingleTrackState rear = centre_to_rear_axle(body_, v);
    body_ = rear_axle_to_centre(single_track_step(rear, steering_target, (rear_speed_target - body_.velocity) / scenario.dt,
                                                  scenario.dt, v), v);
    const double beta = centre_sideslip(body_.steering, v), speed = std::max(0.0, body_.velocity) / std::cos(beta);
    ego_ = {body_.x, body_.y, body_.heading + beta, speed, (speed - ego_.velocity) / scenario.dt,
            centre_curvature(body_.steering, v)};
  }
  ++k_;
}

bool ClosedLoopAgent::cycle(const State& st, kernels::FrenetState& x0, std::span<const Peer> peers,
                            const CycleObserver& on_cycle) {
  const int k = st.time_step;
  const std::size_t points = cfg_.evaluation.grid.points;
  CycleRecord rec;
  rec.step = k;
  const auto t0 = Clock::now();
  SpeedDecision speed = keeper_->behavior().decide(k, x0, peers);
  if (keeper_->choose(k, st, ego_, x0, speed, peers)) s_hint_ = x0.s;
  // Occlusions: phantom road users where the view is blocked, and a speed that can still stop for them.
  std::vector<Phantom> phantoms;
  if (cfg_.occlusion.enabled) {
    try {
      const auto blockers = view_blockers(*scenario_, k, skip_, peers);
      const VisibleArea seen({ego_.x, ego_.y}, blockers, cfg_.occlusion.sensor_range, cfg_.occlusion.rays);
      phantoms = phantom_road_users(*scenario_, keeper_->frame(), keeper_->route().lanelets, x0, seen, cfg_.occlusion,
                                    points, cfg_.sampling.dt, cfg_.uncertainty);
    } catch (const InvalidInput& e) {
      stop(AgentStatus::error, at_step(k) + ": occlusion: " + e.what());
      return false;
    }
    const double cap = cfg_.occlusion.speed_cap
                           ? occlusion_speed_cap(phantoms, x0.s, ego_.velocity, cost_settings_.ego_half_length,
                                                 cost_settings_.ego_half_width, cfg_.occlusion)
                           : std::numeric_limits<double>::infinity();
    if (cap < speed.target) speed.target = cap, speed.reason = SpeedReason::occlusion;
    rec.phantoms = phantoms.size();
  }
  settings_.weights.desired_velocity = speed.target;
  settings_.weights.desired_offset = speed.lateral_target.value_or(0.0);
  rec.target_speed = speed.target, rec.speed_reason = speed.reason, rec.leader = speed.leader;
  rec.lateral_target = speed.lateral_target;
  std::vector<PredictedObstacle> others;
  Evaluated* chosen = &primary_;
  double observer_ms = 0.0;  // completing the chosen batch for the cycle observer
  try {
    settings_.limits = kinematic_limits(cfg_.vehicle, ego_.curvature);
    // Predictions and the checker first: the kernel and the obstacle stage may then run as one pass.
    const auto t1 = Clock::now();
    auto predictions = cfg_.predictor ? cfg_.predictor(*scenario_, k, points)
                                      : predict_from_scenario(*scenario_, k, points, cfg_.uncertainty, cfg_.prediction);
    if (cfg_.predictor)
      for (const PredictedObstacle& p : predictions)
        if (p.states.size() != points)
          throw InvalidInput("the predictor returned " + std::to_string(p.states.size()) + " states for obstacle " +
                             std::to_string(p.id) + " (the horizon has " + std::to_string(points) + " points)");
    for (auto& p : predictions)  // moved: the states are not copied
      if (std::find(skip_.begin(), skip_.end(), p.id) == skip_.end()) others.push_back(std::move(p));
    for (const Peer& p : peers) {
      others.push_back(p.prediction);
      others.back().states.resize(points);  // a longer horizon than this planner's: cut
    }
    // Weight adaptation: the configured weights, changed for this cycle by the adapter if there is one.
    settings_.weights.weight = cfg_.evaluation.weights.weight;
    if (cfg_.weight_adapter) {
      const bool last_optimal = result_.cycles.empty() || result_.cycles.back().outcome == FunnelOutcome::optimal;
      cfg_.weight_adapter(situation(ego_, x0, speed, others, phantoms.size(), last_optimal, cfg_.vehicle, cfg_.sampling.dt),
                          settings_.weights);
      for (std::size_t t = 0; t < soa::kNumCostTerms; ++t)
        if (!(std::isfinite(settings_.weights.weight[t]) && settings_.weights.weight[t] >= 0.0))
          throw InvalidInput("the weight adapter set " +
                             std::string(soa::cost_term_name(static_cast<soa::CostTerm>(t))) + " to " +
                             std::to_string(settings_.weights.weight[t]) + " (weights must be finite and >= 0)");
    }
    rec.weights = settings_.weights.weight;
    for (Phantom& p : phantoms) others.push_back(std::move(p.prediction));  // costs and risk, not the hard check
    const kernels::ObstacleSteps table = to_obstacle_steps(others, points);
    // The funnel's collision check: the recorded future of the obstacles, or, predicting from the present, the
    // predictions of the recorded drives (static shapes and given occupancy sets stay as they are).
    const bool causal = !unseen_drives_.empty();
    if (!checker_ || checker_->steps() != points) checker_.emplace(points);
    CollisionChecker& checker = *checker_;  // reused: no allocation per cycle once warm
    checker.assign_from_scenario(*scenario_, k, causal ? checker_skip_ : skip_, *occupancy_);
    for (const PredictedObstacle& p : others)
      if (std::find(unseen_drives_.begin(), unseen_drives_.end(), p.id) != unseen_drives_.end()) checker.add_prediction(p);
    for (const Peer& p : peers) checker.add_prediction(p.prediction);  // what the other agents plan
    // Reach: the fastest sampled end speed (reference_grid) over the whole horizon, 10 % and 2 m more for the
    // lateral motion and the acceleration's overshoot (from the ego's centre: the goal check takes the centre).
    const double v_fastest = x0.s_dot + cfg_.sampling.a_max / 6.0 * cfg_.sampling.horizon;
    const double reach = 1.1 * v_fastest * cfg_.sampling.horizon + 2.0;
    // A red light's stop line (or the route's end) as a wall across the road in the planner's own check (not the
    // judging): the velocity target alone lets the replanning's continuous acceleration carry the ego over the
    // line. Only within reach of the front bumper: no candidate meets a wall beyond it.
    const bool wall = speed.stop_line_s && *speed.stop_line_s - x0.s <= reach + funnel_settings_.ego_half_length;
    if (wall) checker.add_prediction(stop_wall(keeper_->frame(), *speed.stop_line_s, points));
    if (causal || !peers.empty() || wall) checker.finalize();
    rec.obstacles_ms = ms_since(t1);
    rec.predictions_ms = rec.obstacles_ms;
    rec.kernel_ms = ms_since(t0) - rec.obstacles_ms;  // the behaviour decision
    // One sampling level through the kernel, the obstacle stage, the ordering and the funnel.
    // optimal_only: the batch counts only with an optimal trajectory (FunnelSettings::optimal_only).
    auto run_batch = [&](Evaluated& e, auto&& fill, bool optimal_only = false) {
      FunnelSettings fs_now = funnel_settings_;
      fs_now.optimal_only = optimal_only;
      const auto t_sample = Clock::now();
      fill(e.batch);
      const kernels::ReferencePathView path = keeper_->frame().view();
      if (cfg_.batch_stage) {
        cfg_.batch_stage(e.batch, path, settings_, table, cost_settings_, checker.screen_disks(), e.verdicts);
        rec.kernel_ms += ms_since(t_sample);
      } else {
        kernels::evaluate(e.batch, path, settings_, cfg_.backend, &executor_);
        rec.kernel_ms += ms_since(t_sample);
        const auto t_obst = Clock::now();
        if (cfg_.best_first)
          e.stage.begin(e.batch, path, settings_, table, cost_settings_, cfg_.backend, &executor_,
                        &checker.screen_disks(), &e.verdicts);
        else
          kernels::evaluate_obstacle_costs(e.batch, path, settings_, table, cost_settings_, cfg_.backend, &executor_,
                                           &checker.screen_disks(), &e.verdicts);
        rec.obstacles_ms += ms_since(t_obst);
      }
      const FunnelWorld world{&checker, &*road_, &table, &others, &e.verdicts};
      e.partial = false;
      if (cfg_.best_first && !cfg_.batch_stage) {
        e.funnel = run_funnel_best_first(e.batch, e.stage, e.order, path, settings_, cfg_.backend, world,
                                         fs_now, &executor_, &ordering_);
        const FunnelStatistics& fs = e.funnel.stats;
        e.partial = fs.vectors_evaluated < fs.vectors || fs.ordered < e.order.size();  // observers get it all
        rec.obstacles_ms += fs.obstacles_ms, rec.order_ms += fs.order_ms;
        rec.funnel_ms += fs.total_ms - fs.obstacles_ms - fs.order_ms;
        return;
      }
      const auto t2 = Clock::now();
      kernels::order_trajectories(e.batch, e.order, &executor_, &ordering_);
      rec.order_ms += ms_since(t2);
      e.funnel = run_funnel(e.batch, e.order, path, settings_, cfg_.backend, world, fs_now);
      rec.funnel_ms += e.funnel.stats.total_ms;
    };
    auto run_level = [&](int level, Evaluated& e, bool optimal_only) {
      run_batch(e, [&](soa::TrajectoryBatch& batch) {
        SamplingGrid grid = reference_grid(level, x0, cfg_.sampling);
        if (speed.lateral_target) add_lateral_sample(grid, *speed.lateral_target, cfg_.sampling);
        fill_batch(grid, x0, cfg_.sampling, batch);
      }, optimal_only);
    };
    run_level(cfg_.level, primary_, false);
    // Nothing passed the funnel: look again with the finer grid, and keep what it finds if that is better
    // (an optimal trajectory where the coarse grid had only an emergency one, or a feasible one for none). Where
    // the coarse grid has an emergency trajectory, only an optimal one of the finer grid can replace it: its own
    // emergency choice is not made.
    if (primary_.funnel.outcome != FunnelOutcome::optimal && cfg_.fallback_level > cfg_.level) {
      const bool has_emergency = primary_.funnel.outcome == FunnelOutcome::emergency_risk ||
                                 primary_.funnel.outcome == FunnelOutcome::emergency_stopping;
      run_level(cfg_.fallback_level, finer_, has_emergency);
      rec.finer_sampling = true;
      if (static_cast<int>(finer_.funnel.outcome) < static_cast<int>(primary_.funnel.outcome)) chosen = &finer_;
    }
    // Still nothing: the last optimal plan, continued from here (its end state, reached in the time it had left).
    // The grid's end times and speeds move with the ego, so the way the last cycle found may not be among them;
    // an ego that the last plan took past a standing obstacle then finds every sampled candidate colliding.
    const int frame_key = keeper_->replans() + keeper_->switches();
    if (chosen->funnel.outcome != FunnelOutcome::optimal && last_end_ && last_end_frame_ == frame_key) {
      EndState end = *last_end_;
      end.t1 = std::max(end.t1 - static_cast<double>(since_plan_) * cfg_.sampling.dt, cfg_.sampling.t_min);
      run_batch(continuation_,
                [&](soa::TrajectoryBatch& batch) { fill_batch(std::span(&end, 1), x0, cfg_.sampling, batch); }, true);
      if (continuation_.funnel.outcome == FunnelOutcome::optimal) chosen = &continuation_, rec.continued_plan = true;
    }
    // Still nothing: braking at a constant deceleration from now (CommonRoad's KS model takes the acceleration as
    // its input: no ramp is needed), 30 %, 60 % or all of emergency_deceleration, the gentlest that passes. Each
    // deceleration is sampled twice: down to half the current speed (then held), and down to a stop (or through
    // the horizon where the stop lies beyond it); the funnel takes the cheaper that passes. The sampled stops all
    // start at the current acceleration: at speed none stops as short. The lateral motion runs on (half the
    // current lateral speed times the braking's duration): holding the offset was infeasible (the curvature rate)
    // whenever the ego was moving sideways. Braking shorter than half a second is left to the sampled candidates.
    // Not in the first cycle: nothing was planned before it, and an initial state that no candidate can leave
    // within the collision margin is more often the margin than a danger (the project's ZAM_FastFrenetTest-1_1
    // starts 1.5 m behind a faster leader; braking there made the ego late); the least risky candidate is kept.
    const bool first_cycle = result_.cycles.empty();
    if (chosen->funnel.outcome != FunnelOutcome::optimal && cfg_.emergency_deceleration > 0.0 && !first_cycle)
      for (const double share : {0.3, 0.6, 1.0}) {
        const double decel = std::min(share * cfg_.emergency_deceleration, settings_.limits.a_max);
        kernels::FrenetState from = x0;
        from.s_ddot = -decel;
        std::array<EndState, 2> ends;
        std::size_t n = 0;
        for (const double v1 : {0.5 * x0.s_dot, 0.0}) {
          const double t1 = std::min((x0.s_dot - v1) / decel, cfg_.sampling.horizon);
          if (!(t1 >= 0.5)) continue;
          ends[n++] = {.t1 = t1, .mode = LongitudinalMode::velocity, .v1 = x0.s_dot - decel * t1, .a1 = -decel,
                       .d1 = x0.d + 0.5 * x0.d_dot * t1};
          if (t1 == cfg_.sampling.horizon) break;  // half the speed is not reached within the horizon either
        }
        if (n == 0) continue;
        run_batch(braking_, [&](soa::TrajectoryBatch& batch) {
          fill_batch(std::span(ends.data(), n), from, cfg_.sampling, batch);
        }, true);
        if (braking_.funnel.outcome == FunnelOutcome::optimal) {
          chosen = &braking_, rec.emergency_braking = decel;
          break;
        }
      }
    if (cfg_.safe_infeasible_fallback && chosen->funnel.outcome != FunnelOutcome::optimal && !first_cycle &&
        safe_infeasible(primary_, FunnelWorld{&checker, &*road_, &table, &others, &primary_.verdicts}))
      chosen = &primary_, rec.kinematics_relaxed = true;
    // A goal state's time interval within the horizon, its region within reach, and the choice does not meet the
    // goal: the cheapest safe candidate that does, at this level or else at the finer one (goal_reaching.hpp).
    if (cfg_.prefer_goal_reaching && (chosen == &primary_ || chosen == &finer_) &&
        chosen->funnel.outcome == FunnelOutcome::optimal && goal_time_within(*problem_, k, points) &&
        goal_distance(goal_problem_, *scenario_, {ego_.x, ego_.y}) <= reach) {
      auto goal_t0 = Clock::now();
      const GoalSearch found = prefer_goal_reaching(*chosen, k, FunnelWorld{&checker, &*road_, &table, &others, &chosen->verdicts});
      rec.goal_reaching = found == GoalSearch::replaced;
      rec.funnel_ms += ms_since(goal_t0);
      if (found == GoalSearch::missed && chosen == &primary_ && cfg_.fallback_level > cfg_.level) {
        run_level(cfg_.fallback_level, finer_, true);
        rec.goal_search_finer = true;
        goal_t0 = Clock::now();
        if (finer_.funnel.outcome == FunnelOutcome::optimal &&
            prefer_goal_reaching(finer_, k, FunnelWorld{&checker, &*road_, &table, &others, &finer_.verdicts}) ==
                GoalSearch::replaced)
          chosen = &finer_, rec.goal_reaching = true;
        rec.funnel_ms += ms_since(goal_t0);
      }
      // Nothing feasible and safe meets the goal: one that breaks only the curvature-rate check (relaxed).
      if (found == GoalSearch::missed && !rec.goal_reaching && cfg_.relaxed_goal_reaching) {
        goal_t0 = Clock::now();
        if (prefer_goal_reaching(*chosen, k, FunnelWorld{&checker, &*road_, &table, &others, &chosen->verdicts}, true) ==
            GoalSearch::replaced)
          rec.goal_reaching = rec.kinematics_relaxed = true;
        rec.funnel_ms += ms_since(goal_t0);
      }
    }
    last_end_.reset();
    if (chosen->funnel.outcome == FunnelOutcome::optimal) {
      const soa::TrajectoryBatch& b = chosen->batch;
      const std::uint32_t slot = chosen->funnel.slot, g = b.slot_group[slot];
      const std::size_t lat = b.lateral_slot(slot);
      last_end_ = EndState{.t1 = b.group_t1[g], .mode = LongitudinalMode::velocity, .v1 = b.group_v1[g],
                           .a1 = b.group_a1[g], .d1 = b.lat_d1[lat]};
      last_end_frame_ = frame_key;
    }
    // A cycle observer sees every candidate's exact cost and their order: the blocks the search left out run now
    // (here, while the cycle's obstacles exist; not counted in the cycle's time: the choice is made).
    if (on_cycle && chosen->partial) {
      const auto t_rest = Clock::now();
      complete(*chosen);
      observer_ms = ms_since(t_rest);
    }
  } catch (const InvalidInput& e) {
    stop(AgentStatus::error, at_step(k) + ": " + e.what());
    return false;
  }
  const FunnelResult& fr = chosen->funnel;
  rec.outcome = fr.outcome, rec.risk = fr.risk;
  // The counts are the sampled level's, also where a continuation or a braking candidate was chosen.
  const Evaluated& counted = chosen == &continuation_ || chosen == &braking_ ? primary_ : *chosen;
  rec.trajectories = counted.batch.trajectory_count, rec.feasible = counted.funnel.stats.feasible;
  rec.checked = counted.funnel.stats.checked;
  rec.rejected_collision = counted.funnel.stats.rejected_collision;
  rec.rejected_road = counted.funnel.stats.rejected_road;
  rec.total_ms = ms_since(t0) - observer_ms;
  for (std::size_t slot = 0; slot < counted.batch.slot_size(); ++slot)  // after the clock: a diagnostic
    if (!counted.batch.is_padding(slot))
      for (std::size_t c = 0; c < soa::kNumChecks; ++c)
        rec.infeasible_by_check[c] += counted.batch.first_violation[c][slot] != soa::kNoViolation;
  if (fr.outcome == FunnelOutcome::no_solution || fr.states.size() == 0) {
    result_.cycles.push_back(rec);
    stop(AgentStatus::error, at_step(k) + ": no kinematically feasible trajectory");
    return false;
  }
  using Q = soa::PointQuantity;
  plan_.emplace(fr.states.points());
  for (std::size_t j = 0; j < plan_->size(); ++j)
    (*plan_)[j] = {fr.states.value(Q::x, 0, j), fr.states.value(Q::y, 0, j), fr.states.value(Q::heading, 0, j),
                   fr.states.value(Q::velocity, 0, j), fr.states.value(Q::acceleration, 0, j),
                   fr.states.value(Q::curvature, 0, j)};
  since_plan_ = 0;
  if (on_cycle) on_cycle(CycleView{rec, st, chosen->batch, chosen->order, fr, keeper_->frame(), settings_, cfg_.backend, others});
  result_.cycles.push_back(rec);
  return true;
}

void ClosedLoopAgent::complete(Evaluated& e) {
  if (!e.partial) return;
  e.stage.evaluate_rest();
  kernels::order_trajectories(e.batch, e.order, &executor_, &ordering_);
  e.partial = false;
}

ClosedLoopAgent::GoalSearch ClosedLoopAgent::prefer_goal_reaching(Evaluated& e, int k, const FunnelWorld& world, bool relaxed) {
  const kernels::ReferencePathView path = keeper_->frame().view();
  using Q = soa::PointQuantity;
  static constexpr std::array<Q, 5> kGoalQuantities{Q::x, Q::y, Q::heading, Q::velocity, Q::curvature};
  // In double whatever the backend: a float state's absolute position is a metre off at 1e7 m (far_coordinates).
  const kernels::Backend exact{kernels::Precision::float64, cfg_.backend.isa};
  const double rear = funnel_settings_.rear_axle_offset;
  auto reaches = [&](std::size_t row, int margin) {
    return states_reach_goal(goal_states_, row, goal_problem_, *scenario_, k, rear, margin);
  };
  const std::uint32_t choice = e.funnel.slot;
  kernels::evaluate_states(e.batch, std::span(&choice, 1), path, settings_, exact, goal_states_, kGoalQuantities);
  // A plan that a vehicle a step behind it would follow into the goal too is better (the tracking may arrive a step
  // after the plan; states_reach_goal's lag): a choice that meets the goal only on time is replaced by one that
  // meets it also a step late, if any.
  const bool choice_reaches = reaches(0, 0);
  const GoalSearch none = choice_reaches ? GoalSearch::met : GoalSearch::missed;
  if (choice_reaches && reaches(0, 1)) return none;
  // The feasible candidates' states first (relaxed: those that break the curvature-rate check only; the kernel's
  // verdicts suffice), then, only where some meet the goal, every exact cost and screen verdict (the search's
  // rest) for the walk in cost order.
  const soa::TrajectoryBatch& b = e.batch;
  candidate_slots_.clear();
  // A goal is met at point earliest at the soonest (its time interval's start): a candidate whose first
  // curvature-rate violation lies after point 1 and not beyond that breaks the check on the way (settles below).
  int soonest = std::numeric_limits<int>::max();
  for (const GoalState& g : problem_->goals)
    soonest = std::min(soonest, g.time_step ? static_cast<int>(std::ceil(g.time_step->lo)) - k : 1);
  auto only_curvature_rate = [&](std::uint32_t slot) {
    const int first = b.first_violation[static_cast<std::size_t>(soa::Check::curvature_rate)][slot];
    if (b.feasible[slot] || (first > 1 && first <= soonest)) return false;
    for (std::size_t c = 0; c < soa::kNumChecks; ++c)
      if (c != static_cast<std::size_t>(soa::Check::curvature_rate) && b.first_violation[c][slot] != soa::kNoViolation)
        return false;
    return true;
  };
  for (std::uint32_t slot = 0; slot < b.slot_size(); ++slot)
    if (!b.is_padding(slot) && slot != choice && (relaxed ? only_curvature_rate(slot) : b.feasible[slot] != 0))
      candidate_slots_.push_back(slot);
  if (candidate_slots_.empty()) return none;
  kernels::evaluate_states(e.batch, candidate_slots_, path, settings_, exact, goal_states_, kGoalQuantities);
  goal_tier_.assign(b.slot_size(), 0);  // 1: meets the goal on time only, 2: also a step late
  bool any = false;
  // Relaxed: only those that ask for more than the steering rate at their start alone, up to the goal (the vehicle
  // steers at its limit, then catches up), not on the way (a turn it cannot follow where it gets there).
  for (std::size_t row = 0; row < candidate_slots_.size(); ++row) {
    const int g = first_goal_point(goal_states_, row, goal_problem_, *scenario_, k, rear);  // > 0: meets it on time
    if (g < 0 || (relaxed && !curvature_rate_only_at_start(goal_states_, row, settings_.limits.kappa_dot_max,
                                                           settings_.grid.dt, static_cast<std::size_t>(g))))
      continue;
    goal_tier_[candidate_slots_[row]] = reaches(row, 1) ? 2 : 1, any = true;
  }
  if (!any) return none;
  complete(e);
  // Those that meet the goal also a step late first, then (unless the choice meets it) the others, in cost order;
  // the screen's proven collisions left out.
  std::vector<std::uint32_t>& also_late = goal_also_late_;
  std::vector<std::uint32_t>& on_time = goal_on_time_;
  also_late.clear(), on_time.clear();
  for (const std::uint32_t slot : e.order) {
    if (!relaxed && !b.feasible[slot]) break;  // feasible first in the order
    if (goal_tier_[slot] == 0 || (slot < e.verdicts.size() && e.verdicts[slot] == kernels::ScreenVerdict::hit)) continue;
    (goal_tier_[slot] == 2 ? also_late : on_time).push_back(slot);
  }
  if (choice_reaches) on_time.clear();
  FunnelSettings fs = funnel_settings_;
  fs.optimal_only = true, fs.ignore_kinematics = relaxed;
  FunnelResult r;
  for (const auto* tier : {&also_late, &on_time})
    if (!tier->empty() && (r = run_funnel(e.batch, *tier, path, settings_, cfg_.backend, world, fs)).outcome == FunnelOutcome::optimal)
      break;
  if (r.outcome != FunnelOutcome::optimal) return none;
  e.funnel.slot = r.slot, e.funnel.risk = r.risk, e.funnel.states = std::move(r.states);
  return GoalSearch::replaced;
}

bool ClosedLoopAgent::safe_infeasible(Evaluated& e, const FunnelWorld& world) {
  complete(e);
  const soa::TrajectoryBatch& b = e.batch;
  // (first violating point, position in the cost order) of each infeasible candidate; the latest violation first.
  infeasible_.clear();
  for (std::size_t rank = 0; rank < e.order.size(); ++rank) {
    const std::uint32_t slot = e.order[rank];
    if (b.feasible[slot]) continue;
    int first = std::numeric_limits<int>::max();
    for (std::size_t c = 0; c < soa::kNumChecks; ++c)
      if (const int v = b.first_violation[c][slot]; v != soa::kNoViolation) first = std::min(first, v);
    infeasible_.push_back({-first, static_cast<std::uint32_t>(rank)});
  }
  if (infeasible_.empty()) return false;
  std::sort(infeasible_.begin(), infeasible_.end());
  candidate_slots_.clear();
  // All of them: on the shared set the safe one lay beyond the first 64 in every problem it saved (the exact checks
  // of the others cost up to ~30 ms in such a cycle, which would otherwise be an emergency).
  for (const auto& [first, rank] : infeasible_) candidate_slots_.push_back(e.order[rank]);
  FunnelSettings fs = funnel_settings_;
  fs.optimal_only = true, fs.ignore_kinematics = true;
  FunnelResult r = run_funnel(e.batch, candidate_slots_, keeper_->frame().view(), settings_, cfg_.backend, world, fs);
  if (r.outcome != FunnelOutcome::optimal) return false;
  e.funnel.outcome = r.outcome, e.funnel.slot = r.slot, e.funnel.risk = r.risk, e.funnel.states = std::move(r.states);
  return true;
}

}  // namespace fastfrenet::planner
