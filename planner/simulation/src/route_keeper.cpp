#include "route_keeper.hpp"

#include <algorithm>
#include <cmath>

#include "fastfrenet/frame/spline_fit.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/motion/vehicle.hpp"
#include "fastfrenet/simulation/road_fit.hpp"

namespace fastfrenet::planner {

RouteOptions route_options(const PlannerConfig& cfg, double speed) {
  RouteOptions o;
  if (cfg.lane_change_time > 0.0) o.lane_change_length = std::max(60.0, cfg.lane_change_time * std::max(0.0, speed));
  return o;
}

RouteKeeper::RouteKeeper(const Scenario& scenario, const PlanningProblem& problem, const PlannerConfig& config,
                         Route route, double cruise, double cap, std::vector<ElementId> skip,
                         const RoadBoundary* road)
    : scenario_(&scenario), problem_(&problem), config_(&config), road_(road), cruise_(cruise), cap_(cap),
      kappa_dot_max_(kinematic_limits(config.vehicle).kappa_dot_max), skip_(std::move(skip)),
      active_(make(std::move(route))), next_choice_step_(problem.initial.time_step) {}

RouteKeeper::Active RouteKeeper::make(Route route) const {
  Active a{std::move(route), nullptr, nullptr};
  ReferencePath path = fit_reference_path(a.route.centre_line, config_->fit).path;
  if (road_ && config_->fit_to_road) {
    const bool ks = config_->tracking == PlannerConfig::Tracking::single_track;
    const double margin = ks ? kTrackingRoadMargin : 0.0;  // as the funnel's road check
    const RoadFitBox box{.half_length = 0.5 * config_->vehicle.length + margin,
                         .half_width = 0.5 * config_->vehicle.width + margin,
                         .rear_axle_offset = ks ? config_->vehicle.b : 0.0};
    path = fit_reference_to_road(path, *road_, box, config_->fit, config_->road_fit).path;
  }
  a.frame = std::make_unique<CurvilinearFrame>(path);
  a.behavior = std::make_unique<BehaviorPlanner>(*scenario_, *problem_, a.route, *a.frame, cruise_, cap_,
                                                 config_->vehicle.length, config_->vehicle.width, skip_,
                                                 config_->behavior, kappa_dot_max_);
  return a;
}

bool RouteKeeper::replan(const State& here, const CartesianState& pose) {
  PlanningProblem from_here = *problem_;
  from_here.initial = here;
  std::optional<Route> r = plan_route(*scenario_, from_here);
  if (!r || r->centre_line.size() < 2) return false;
  try {
    Active next = make(std::move(*r));
    (void)next.frame->to_frenet(pose);
    active_ = std::move(next);
  } catch (const InvalidInput&) {
    return false;  // keep the old route
  }
  ++replans_;
  alternatives_.clear();
  alternatives_known_ = false;
  return true;
}

bool RouteKeeper::choose(int k, const State& here, const CartesianState& pose, kernels::FrenetState& x0,
                         SpeedDecision& speed, std::span<const Peer> peers) {
  const PlannerConfig& cfg = *config_;
  if (cfg.route_candidates < 2 || speed.reason != SpeedReason::following || k < next_choice_step_) return false;
  const int every = std::max(1, static_cast<int>(std::lround(1.0 / scenario_->dt)));
  next_choice_step_ = k + every;
  if (!alternatives_known_) {
    PlanningProblem from_here = *problem_;
    from_here.initial = here;
    const auto& current = active_.route.lanelets;
    for (Route& r : candidate_routes(*scenario_, from_here, static_cast<std::size_t>(cfg.route_candidates))) {
      if (r.centre_line.size() < 2 || r.lanelets == current ||
          (r.lanelets.size() <= current.size() && std::equal(r.lanelets.rbegin(), r.lanelets.rend(), current.rbegin())))
        continue;  // the current route, or what is left of it
      try {
        alternatives_.push_back(make(std::move(r)));
      } catch (const InvalidInput&) {
      }
    }
    alternatives_known_ = true;
  }
  Active* best = nullptr;
  kernels::FrenetState best_x{};
  SpeedDecision best_speed = speed;
  for (Active& a : alternatives_) {
    kernels::FrenetState xa;
    try {
      xa = a.frame->to_frenet(pose);
    } catch (const InvalidInput&) {
      continue;
    }
    if (std::abs(xa.d) > cfg.route_replan_offset || xa.s > a.frame->path_end()) continue;  // not from here
    const SpeedDecision da = a.behavior->decide(k, xa, peers);
    if (da.reason != SpeedReason::following && da.target >= best_speed.target + cfg.behavior.overtake_min_speed_gain)
      best = &a, best_x = xa, best_speed = da;
  }
  if (!best) return false;
  active_ = std::move(*best);
  alternatives_.clear();
  alternatives_known_ = false;
  x0 = best_x, speed = best_speed;
  next_choice_step_ = k + std::max(static_cast<int>(std::lround(cfg.route_choice_hold / scenario_->dt)), every);
  ++switches_;
  return true;
}

}  // namespace fastfrenet::planner
