#include "fastfrenet/planner/routing.hpp"

#include <gtest/gtest.h>

#include "planner/scenario_fixture.hpp"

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
  // The reference line crosses over along the pair: lanelet 1's centre up to its middle, then lanelet 2's.
  EXPECT_DOUBLE_EQ(r->centre_line.front().y, 1.75);
  EXPECT_DOUBLE_EQ(r->centre_line.back().y, 5.25);
  EXPECT_FALSE(ff::planner::shortest_route(s, 3, goal));  // no way back from lanelet 3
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

}  // namespace
