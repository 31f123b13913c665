#include "fastfrenet/scenario/routing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>

#include "fastfrenet/kernels/errors.hpp"

#include "fixtures/road.hpp"
#include "fixtures/scenario.hpp"

namespace ff = fastfrenet;
using ff::planner::ElementId;

namespace {

TEST(Routing, FollowsSuccessorsToALaneletGoal) {
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  const auto r = ff::planner::plan_route(s, s.planning_problems[0]);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->lanelets, (std::vector<ElementId>{1, 3}));
  ASSERT_EQ(r->centre_line.size(), 3u);  // 0 -> 50 on lanelet 1, then to 80 on lanelet 3 (junction merged)
  EXPECT_DOUBLE_EQ(r->centre_line.back().x, 80.0);
  EXPECT_DOUBLE_EQ(r->centre_line.back().y, 1.75);
  EXPECT_DOUBLE_EQ(r->cost, 30.0);  // the length of lanelet 3
}

TEST(Routing, ChangesLaneToASameDirectionNeighbour) {
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  const std::vector<ElementId> goal{2};
  const auto r = ff::planner::shortest_route(s, 1, goal, {.lane_change_cost = 12.0});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->lanelets, (std::vector<ElementId>{1, 2}));
  EXPECT_DOUBLE_EQ(r->cost, 12.0);
  // The reference line crosses over along the whole pair with a smoothstep: from lanelet 1's centre (y 1.75) to
  // lanelet 2's (5.25), half way at the middle, leaving and arriving tangentially, without a kink.
  const auto& c = r->centre_line;
  EXPECT_DOUBLE_EQ(c.front().y, 1.75);
  EXPECT_DOUBLE_EQ(c.back().y, 5.25);
  ASSERT_GT(c.size(), 40u);  // about 1 m spacing over 50 m
  for (std::size_t i = 1; i < c.size(); ++i) {
    EXPECT_GT(c[i].x, c[i - 1].x);
    EXPECT_GE(c[i].y, c[i - 1].y);
    const double u = c[i].x / 50.0;
    EXPECT_NEAR(c[i].y, 1.75 + 3.5 * u * u * (3 - 2 * u), 1e-9);
  }
  EXPECT_LT((c[1].y - c[0].y) / (c[1].x - c[0].x), 0.01);  // tangential at both ends
  EXPECT_LT((c.back().y - c[c.size() - 2].y) / (c.back().x - c[c.size() - 2].x), 0.01);
  EXPECT_FALSE(ff::planner::shortest_route(s, 3, goal));  // no way back from lanelet 3
}

TEST(Routing, ALaneChangeFromTheStartCrossesOverInItsLength) {
  // Two 400 m lanes side by side (centres y 1.75 and 5.25), the route from x = 100 in lane 1 to lane 2: with
  // lane_change_length 60 m the reference keeps lane 1's centre up to the start, crosses over by the smoothstep
  // between x = 100 and 160 and keeps lane 2's centre after; later lane changes and length 0 still cross over
  // along the whole pair (ChangesLaneToASameDirectionNeighbour).
  const auto s = ff::test::two_parallel_lanes(400.0);
  const std::vector<ElementId> goal{2};
  ff::planner::RouteOptions o;
  o.lane_change_length = 60.0, o.start = ff::planner::Point2{100.0, 1.75};
  const auto r = ff::planner::shortest_route(s, 1, goal, o);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->lanelets, (std::vector<ElementId>{1, 2}));
  for (const auto& p : r->centre_line) {
    const double u = std::clamp((p.x - 100.0) / 60.0, 0.0, 1.0);
    EXPECT_NEAR(p.y, 1.75 + 3.5 * u * u * (3 - 2 * u), 1e-9) << "at x = " << p.x;
  }
  // Along the whole pair without a length: half way (y 3.5) at x = 200.
  o.lane_change_length = 0.0;
  const auto whole = ff::planner::shortest_route(s, 1, goal, o);
  ASSERT_TRUE(whole);
  for (const auto& p : whole->centre_line)
    if (std::abs(p.x - 200.0) < 1e-9) EXPECT_NEAR(p.y, 3.5, 1e-9);
}

TEST(Routing, LaneletsUnderAPointIncludeSharedBoundaries) {
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  EXPECT_EQ(ff::planner::lanelets_at(s, {10, 1}), (std::vector<ElementId>{1}));
  EXPECT_EQ(ff::planner::lanelets_at(s, {10, 3.5}), (std::vector<ElementId>{1, 2}));
  EXPECT_TRUE(ff::planner::lanelets_at(s, {10, -1}).empty());
}

TEST(Routing, GoalWithoutPositionTakesTheLongestContinuation) {
  auto s = ff::planner::read_commonroad(ff::test::kScenario);
  auto& goals = s.planning_problems[0].goals;
  goals.resize(1);
  goals[0].lanelets.clear();
  const auto r = ff::planner::plan_route(s, s.planning_problems[0]);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->lanelets, (std::vector<ElementId>{1, 3}));
}

// A two-lane road of four 20 m segments: right lane 1 -> ... -> 4, left lane 11 -> ... -> 14, lane changes both
// ways between i and 10 + i.
ff::planner::Scenario two_lane_road() {
  ff::planner::Scenario s;
  for (int lane = 0; lane < 2; ++lane)
    for (int i = 1; i <= 4; ++i) {
      ff::planner::Lanelet l;
      l.id = 10 * lane + i;
      const double y = 3.5 * lane;
      l.right = {{20.0 * (i - 1), y - 1.75}, {20.0 * i, y - 1.75}};
      l.left = {{20.0 * (i - 1), y + 1.75}, {20.0 * i, y + 1.75}};
      l.center = {{20.0 * (i - 1), y}, {20.0 * i, y}};
      if (i < 4) l.successors = {l.id + 1};
      if (i > 1) l.predecessors = {l.id - 1};
      if (lane == 0) l.adjacent_left = ff::planner::Lanelet::Neighbour{l.id + 10, true};
      else l.adjacent_right = ff::planner::Lanelet::Neighbour{l.id - 10, true};
      s.lanelets.push_back(l);
    }
  return s;
}

TEST(Routing, KShortestRoutesAreEveryLooplessRouteInCostOrder) {
  const auto s = two_lane_road();
  const ff::planner::RouteOptions o{.lane_change_cost = 7.0};
  const std::vector<ElementId> goal{4};
  // Independent truth: every loopless path from 1 that first reaches the goal at its end, by depth-first search.
  std::vector<std::pair<double, std::vector<ElementId>>> all;
  std::vector<ElementId> path{1};
  std::function<void(double)> dfs = [&](double cost) {
    if (path.back() == 4) return all.push_back({cost, path});
    const auto& l = *s.lanelet(path.back());
    std::vector<std::pair<ElementId, double>> next;
    for (ElementId n : l.successors) next.push_back({n, 20.0});
    if (l.adjacent_left) next.push_back({l.adjacent_left->id, 7.0});
    if (l.adjacent_right) next.push_back({l.adjacent_right->id, 7.0});
    for (auto [n, c] : next) {
      if (std::find(path.begin(), path.end(), n) != path.end()) continue;
      path.push_back(n);
      dfs(cost + c);
      path.pop_back();
    }
  };
  dfs(0.0);
  std::sort(all.begin(), all.end());
  ASSERT_EQ(all.size(), 8u);  // the lane changes at segments 1-3: each one's choice of lane decides

  const auto routes = ff::planner::shortest_routes(s, 1, goal, 100, o);
  ASSERT_EQ(routes.size(), all.size());  // asks for more than exist: gets all of them, each once
  std::set<std::vector<ElementId>> seen;
  for (std::size_t i = 0; i < routes.size(); ++i) {
    EXPECT_DOUBLE_EQ(routes[i].cost, all[i].first) << "route " << i;
    EXPECT_TRUE(seen.insert(routes[i].lanelets).second) << "route " << i << " repeats an earlier one";
    EXPECT_TRUE(std::any_of(all.begin(), all.end(), [&](const auto& a) { return a.second == routes[i].lanelets; }));
  }
  EXPECT_EQ(routes.front().lanelets, (std::vector<ElementId>{1, 2, 3, 4}));
  EXPECT_EQ(routes.front().lanelets, ff::planner::shortest_route(s, 1, goal, o)->lanelets);

  const auto two = ff::planner::shortest_routes(s, 1, goal, 2, o);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_DOUBLE_EQ(two[1].cost, all[1].first);
  EXPECT_THROW(ff::planner::shortest_routes(s, 1, goal, 0, o), ff::InvalidInput);
  EXPECT_TRUE(ff::planner::shortest_routes(s, 4, std::vector<ElementId>{1}, 3, o).empty());  // no way back
}

TEST(Routing, CandidateRoutesOfAPlanningProblemStartWithItsRoute) {
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  const auto& p = s.planning_problems[0];
  const auto routes = ff::planner::candidate_routes(s, p, 3);
  ASSERT_FALSE(routes.empty());
  EXPECT_EQ(routes.front().lanelets, ff::planner::plan_route(s, p)->lanelets);
  for (std::size_t i = 1; i < routes.size(); ++i) EXPECT_LE(routes[i - 1].cost, routes[i].cost);
  EXPECT_THROW(ff::planner::candidate_routes(s, p, 0), ff::InvalidInput);
}

TEST(Routing, CentreLineDoesNotDoubleBackAtOverlappingJoins) {
  // Lanelet 2 starts 0.6 m before lanelet 1 ends (as real maps have it), and lanelet 1 has a point that goes back.
  ff::planner::Scenario s;
  ff::planner::Lanelet a, b;
  a.id = 1;
  a.center = {{0, 0}, {5, 0}, {9.8, 0}, {9.7, 0.01}, {10, 0}};
  a.successors = {2};
  b.id = 2;
  b.center = {{9.4, 0}, {12, 0}, {20, 0}};
  b.predecessors = {1};
  s.lanelets = {a, b};
  const auto r = ff::planner::shortest_route(s, 1, std::vector<ElementId>{2});
  ASSERT_TRUE(r);
  const auto& c = r->centre_line;
  for (std::size_t i = 1; i < c.size(); ++i) EXPECT_GT(c[i].x, c[i - 1].x) << i;
  EXPECT_DOUBLE_EQ(c.front().x, 0.0);
  EXPECT_DOUBLE_EQ(c.back().x, 20.0);
}

TEST(Routing, InAJunctionTheStartIsTheBestHeadingLaneletThatLeadsToTheGoal) {
  // Lanelets 1 (heading 0, a dead end) and 2 (heading ~0.45 rad, on to 3) overlap at the start (2, 0).
  auto s = ff::planner::read_commonroad(ff::test::kScenario);
  ff::planner::Lanelet dead_end, turn, exit;
  dead_end.id = 101;
  dead_end.right = {{0, -1.75}, {20, -1.75}};
  dead_end.left = {{0, 1.75}, {20, 1.75}};
  dead_end.center = {{0, 0}, {20, 0}};
  turn.id = 102;
  turn.right = {{0, -1.75}, {20, 8}};
  turn.left = {{0, 1.75}, {20, 11.5}};
  turn.center = {{0, 0}, {20, 9.75}};
  turn.successors = {103};
  exit.id = 103;
  exit.right = {{20, 8}, {40, 8}};
  exit.left = {{20, 11.5}, {40, 11.5}};
  exit.center = {{20, 9.75}, {40, 9.75}};
  exit.predecessors = {102};
  s.lanelets = {dead_end, turn, exit};
  ff::planner::PlanningProblem p;
  p.initial.position = {2, 0};
  p.initial.orientation = 0.0;
  p.goals.resize(1);
  p.goals[0].lanelets = {103};
  const auto r = ff::planner::plan_route(s, p);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->lanelets, (std::vector<ElementId>{102, 103}));
  p.goals[0].lanelets.clear();  // no goal position: the longest continuation of the best-heading lanelet
  EXPECT_EQ(ff::planner::plan_route(s, p)->lanelets, (std::vector<ElementId>{101}));
  p.initial.position = {2, -30};  // off the road
  EXPECT_FALSE(ff::planner::plan_route(s, p));
}

TEST(Routing, AtAJunctionTheGoalLaneletRunsInTheGoalsOrientation) {
  // From lanelet 1, straight on (2, heading 0) and a left turn (3, heading ~0.5) both cover the goal box at (3, 2.5):
  // the goal's orientation interval picks the lanelet (within 0.35 rad); with none or an unmatched one, both stay
  // goals and the shortest route wins.
  ff::planner::Scenario s;
  ff::planner::Lanelet a, straight, turn;
  a.id = 1, a.right = {{-20, 0}, {0, 0}}, a.left = {{-20, 3.5}, {0, 3.5}}, a.center = {{-20, 1.75}, {0, 1.75}};
  a.successors = {2, 3};
  straight.id = 2, straight.right = {{0, 0}, {40, 0}}, straight.left = {{0, 3.5}, {40, 3.5}};
  straight.center = {{0, 1.75}, {40, 1.75}}, straight.predecessors = {1};
  turn.id = 3, turn.right = {{0, 0}, {35, 19}}, turn.left = {{0, 3.5}, {33, 22}};
  turn.center = {{0, 1.75}, {34, 20.5}}, turn.predecessors = {1};
  s.lanelets = {a, straight, turn};
  ff::planner::PlanningProblem p;
  p.initial.position = {-15, 1.75};
  p.goals.resize(1);
  ff::planner::Shape box;
  box.kind = ff::planner::Shape::Kind::rectangle, box.length = 2.0, box.width = 1.0, box.center = {3, 2.5};
  p.goals[0].position = {box};
  ASSERT_EQ(ff::planner::lanelets_at(s, box.center), (std::vector<ElementId>{2, 3}));
  p.goals[0].orientation = ff::planner::Interval{0.4, 0.6};
  EXPECT_EQ(ff::planner::plan_route(s, p)->lanelets, (std::vector<ElementId>{1, 3}));
  p.goals[0].orientation = ff::planner::Interval{-0.1, 0.1};
  EXPECT_EQ(ff::planner::plan_route(s, p)->lanelets, (std::vector<ElementId>{1, 2}));
  p.goals[0].orientation = ff::planner::Interval{2.0, 2.2};  // neither: both remain goals
  EXPECT_EQ(ff::planner::candidate_routes(s, p, 3).size(), 2u);
}

TEST(Routing, LaneChangeOnAbsurdlyLongLaneletsStaysBounded) {
  // Found by the fuzzer: the crossover sampled about one point per metre, so a 1e12 m pair never finished.
  ff::planner::Scenario s;
  ff::planner::Lanelet a, b;
  a.id = 1;
  a.center = {{0, 0}, {1e12, 0}};
  a.adjacent_left = ff::planner::Lanelet::Neighbour{2, true};
  b.id = 2;
  b.center = {{0, 3.5}, {1e12, 3.5}};
  s.lanelets = {a, b};
  const auto r = ff::planner::shortest_route(s, 1, std::vector<ElementId>{2});
  ASSERT_TRUE(r);
  EXPECT_LE(r->centre_line.size(), 10001u);
  EXPECT_DOUBLE_EQ(r->centre_line.back().y, 3.5);
}

}  // namespace
