#pragma once
/// \file
/// Route planning on the lanelet network (paper module M1): Dijkstra over longitudinal successors and lane changes
/// to same-direction neighbours, from the lanelet under the initial state to the goal's lanelets.

#include <optional>
#include <span>
#include <vector>

#include "fastfrenet/scenario/scenario.hpp"

namespace fastfrenet::planner {

struct RouteOptions {
  double lane_change_cost = 30.0;    ///< cost of a lane change, in metres of driving
  double max_start_distance = 5.0;   ///< m: the initial state may lie this far outside every lanelet
  /// m over which the reference line crosses over where the route leaves its first lanelet by a lane change
  /// (at least 1 m; capped by the lanelets' length), from `start`. 0, and every later lane change: along the whole
  /// lanelet pair (on a 400 m highway pair the crossing then takes the whole pair, and a goal in the neighbour
  /// lane is reached only in its middle).
  double lane_change_length = 0.0;
  /// Where the driving starts (plan_route and candidate_routes set it to the initial position when it is unset).
  std::optional<Point2> start;
};

struct Route {
  std::vector<ElementId> lanelets;   ///< in driving order; a lane change appears as consecutive neighbours
  /// The reference line: the centre lines of the lanelets driven along (a lanelet left by a lane change is
  /// replaced by its neighbour), joined in order. Input for fit_reference_path / CurvilinearFrame.
  std::vector<Point2> centre_line;
  double cost = 0.0;
};

/// Lanelets whose polygon contains p (boundary included).
std::vector<ElementId> lanelets_at(const Scenario& scenario, Point2 p);

/// Cheapest route from `start` to any of `goals` (successor edges cost the next lanelet's centre-line length, lane
/// changes lane_change_cost); nullopt if none is reachable.
std::optional<Route> shortest_route(const Scenario& scenario, ElementId start, std::span<const ElementId> goals,
                                    const RouteOptions& options = {});

/// Up to k cheapest loopless routes from `start` to any of `goals`, cheapest first (Yen's algorithm over the same
/// graph and costs as shortest_route; equal costs are ordered by their lanelet ids). Fewer when fewer exist; empty
/// when none does. The alternatives differ in where they change lanes or which branch they take: the behaviour
/// planner's lane choices. Throws InvalidInput for k == 0.
std::vector<Route> shortest_routes(const Scenario& scenario, ElementId start, std::span<const ElementId> goals,
                                   std::size_t k, const RouteOptions& options = {});

/// The route of a planning problem: from the lanelet under its initial state to the lanelets of its goal states
/// (their lanelet references, or the lanelets under the centres of their shapes; where several overlap there, those
/// running in the goal's orientation interval, within 0.35 rad). Where several lanelets overlap
/// the start (junctions), they are tried by how closely their heading matches the initial orientation (within 90
/// degrees), and the first from which a goal is reachable is used. For goals without a position, the longest
/// drivable chain of successors of the best-heading start lanelet. nullopt when the start is off the road
/// (farther than max_start_distance) or no goal lanelet is reachable.
std::optional<Route> plan_route(const Scenario& scenario, const PlanningProblem& problem,
                                const RouteOptions& options = {});

/// Up to k candidate routes of a planning problem, cheapest first: shortest_routes from plan_route's start lanelet
/// to its goal lanelets (the first is plan_route's route); for goals without a position, the single longest
/// continuation. Empty when the start is off the road or no goal lanelet is reachable. Throws InvalidInput for k == 0.
std::vector<Route> candidate_routes(const Scenario& scenario, const PlanningProblem& problem, std::size_t k,
                                    const RouteOptions& options = {});

}  // namespace fastfrenet::planner
