#pragma once
/// \file
/// Internal to the closed loop: the route it follows, with that route's frame and behaviour planner (kept together:
/// the planner points into the frame), and the two ways the route changes during a run: re-planning from the ego's
/// position when it has left the route, and the lane choice among candidate routes behind a slower leader.

#include <memory>
#include <vector>

#include "fastfrenet/behavior/behavior.hpp"
#include "fastfrenet/frame/curvilinear_frame.hpp"
#include "fastfrenet/scenario/routing.hpp"
#include "fastfrenet/funnel/road_boundary.hpp"
#include "fastfrenet/simulation/closed_loop.hpp"

namespace fastfrenet::planner {

/// m of road kept beyond the ego's box along the plan when the KS model tracks it (its body heading follows the
/// plan's within a few milliradians: millimetres at the box's corners).
inline constexpr double kTrackingRoadMargin = 0.02;

/// The route planner's options of the closed loop: a planned lane change crosses over within cfg.lane_change_time
/// seconds at `speed` (at least 30 m) from the ego's position.
RouteOptions route_options(const PlannerConfig& cfg, double speed);

class RouteKeeper {
 public:
  /// Fits `route`'s reference path (moved where the ego's box would leave `road`, when config.road_fit is on and
  /// a road is given; road_fit.hpp) and builds its behaviour planner (cruise / cap: the run's, kept through every
  /// route change). Throws InvalidInput when the centre line cannot be fitted.
  RouteKeeper(const Scenario& scenario, const PlanningProblem& problem, const PlannerConfig& config, Route route,
              double cruise, double cap, std::vector<ElementId> skip, const RoadBoundary* road = nullptr);

  const Route& route() const noexcept { return active_.route; }
  const CurvilinearFrame& frame() const noexcept { return *active_.frame; }
  const BehaviorPlanner& behavior() const noexcept { return *active_.behavior; }
  int replans() const noexcept { return replans_; }
  int switches() const noexcept { return switches_; }

  /// The route planned anew from `here` (the lanelet under the ego to the goal). Not taken (false) when no route
  /// is found or its frame cannot hold `pose` (the new route heads away from the ego).
  bool replan(const State& here, const CartesianState& pose);

  /// Lane choice at time step k: when `speed` says a slower leader is followed, the other candidate routes from
  /// `here` (computed once per route, at most once a second) are asked for their decision; the first that lets the
  /// ego go at least overtake_min_speed_gain faster without following becomes the route, and is kept for
  /// route_choice_hold. Returns whether it switched; then x0 and speed are those of the new route.
  /// `peers`: the other agents of a multi-agent run, seen by the candidates' behaviour decisions.
  bool choose(int k, const State& here, const CartesianState& pose, kernels::FrenetState& x0, SpeedDecision& speed,
              std::span<const Peer> peers = {});

 private:
  struct Active {
    Route route;
    std::unique_ptr<CurvilinearFrame> frame;
    std::unique_ptr<BehaviorPlanner> behavior;
  };
  Active make(Route route) const;  ///< throws InvalidInput from the fit

  const Scenario* scenario_;
  const PlanningProblem* problem_;
  const PlannerConfig* config_;
  const RoadBoundary* road_;
  double cruise_, cap_, kappa_dot_max_;
  std::vector<ElementId> skip_;
  Active active_;
  std::vector<Active> alternatives_;
  bool alternatives_known_ = false;
  int next_choice_step_;
  int replans_ = 0, switches_ = 0;
};

}  // namespace fastfrenet::planner
