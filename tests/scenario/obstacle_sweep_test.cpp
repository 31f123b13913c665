// Reads every shared CommonRoad scenario and checks, for every obstacle over its lifetime, that the states and
// occupied regions (obstacle.cpp) agree with the file: a region wherever it exists, none outside; and that
// candidate routes start with the planning problem's route and come in cost order.

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "fastfrenet/scenario/goal.hpp"
#include "fastfrenet/scenario/routing.hpp"
#include "fastfrenet/scenario/scenario.hpp"
#include "fixtures/shared_scenarios.hpp"

namespace ff = fastfrenet;
using ff::planner::Obstacle;

namespace {

TEST(ObstacleSweep, SharedScenarioObstaclesOccupyARegionExactlyWhileTheyExist) {
  if (!ff::test::have_shared_scenarios()) GTEST_SKIP() << "no shared scenarios at " << FASTFRENET_SHARED_SCENARIOS;
  std::size_t obstacles = 0, steps = 0, occupancy_sets = 0, uncertain = 0, problems = 0, alternatives = 0;
  ff::test::for_each_shared_scenario([&](const std::string& name, const ff::planner::Scenario& s) {
    SCOPED_TRACE(name);
    for (const Obstacle& o : s.obstacles) {
      ++obstacles;
      occupancy_sets += !o.occupancies.empty();
      const int first = o.first_step();
      const int last = o.last_step().value_or(first + 20);
      EXPECT_FALSE(o.exists_at(first - 1) && o.last_step()) << "obstacle " << o.id;
      if (o.last_step()) {
        EXPECT_FALSE(o.exists_at(last + 1)) << "obstacle " << o.id;
      }
      for (int k = first; k <= last; ++k) {
        ++steps;
        const auto occ = o.occupancy_at(k);
        const auto st = o.state_at(k);
        if (st) {
          uncertain += !st->position_region.empty();
          // The state's position lies inside the region where the shape is around the obstacle's origin (road
          // boundary polygons and offset rectangles in the shared files are not).
          const bool around_origin = !o.shape.empty() && std::all_of(o.shape.begin(), o.shape.end(), [](const auto& sh) {
            return ff::planner::shape_contains(sh, {0.0, 0.0});
          });
          if (around_origin) {
            EXPECT_TRUE(std::any_of(occ.begin(), occ.end(), [&](const ff::planner::Shape& sh) {
              return ff::planner::shape_contains(sh, st->position);
            })) << "obstacle " << o.id << " step " << k;
          }
        }
        // Gaps are possible only where the file's steps are not consecutive: the reader names that obstacle.
        if (occ.empty() && o.role != Obstacle::Role::phantom) {
          const std::string named = "obstacle " + std::to_string(o.id) + ": trajectory time steps are not consecutive";
          EXPECT_TRUE(std::any_of(s.warnings.begin(), s.warnings.end(),
                                  [&](const std::string& w) { return w.find(named) != std::string::npos; }))
              << "obstacle " << o.id << " has no region at step " << k;
        }
      }
    }
    for (const auto& p : s.planning_problems) {
      const auto route = ff::planner::plan_route(s, p);
      const auto routes = ff::planner::candidate_routes(s, p, 3);
      ASSERT_EQ(routes.empty(), !route) << "problem " << p.id;
      if (!route) continue;
      ++problems;
      alternatives += routes.size() - 1;
      EXPECT_EQ(routes.front().lanelets, route->lanelets) << "problem " << p.id;
      for (std::size_t i = 1; i < routes.size(); ++i) EXPECT_LE(routes[i - 1].cost, routes[i].cost);
    }
  });
  std::printf("obstacles: %zu over %zu steps (%zu with occupancy sets, %zu uncertain states); %zu routes with %zu "
              "alternatives\n", obstacles, steps, occupancy_sets, uncertain, problems, alternatives);
  EXPECT_GT(obstacles, 1000u);
  EXPECT_GT(problems, 280u);
}

}  // namespace
