// Closed-loop planning on scenarios written for the tests: the run ends with the status CommonRoad's semantics give.

#include "fastfrenet/planner/closed_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/evaluate.hpp"
#include "planner/scenario_fixture.hpp"

namespace ff = fastfrenet;

namespace {

TEST(ClosedLoop, ReachesTheGoalOfTheTestScenario) {
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  const auto cfg = ff::planner::PlannerConfig::defaults();
  const auto r = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  std::printf("status %s (%s) after %zu cycles, final step %d, x = %.2f, v = %.2f\n",
              std::string(ff::planner::status_name(r.status)).c_str(), r.message.c_str(), r.cycles.size(),
              r.final_step, r.ego.back().position.x, r.ego.back().velocity);
  EXPECT_TRUE(r.status == ff::planner::AgentStatus::goal_reached ||
              r.status == ff::planner::AgentStatus::goal_reached_faster)
      << ff::planner::status_name(r.status) << ": " << r.message;
  ASSERT_EQ(r.ego.size(), r.cycles.size() + 1);
  // The states are consecutive steps of a drivable motion.
  for (std::size_t i = 1; i < r.ego.size(); ++i) {
    EXPECT_EQ(r.ego[i].time_step, r.ego[i - 1].time_step + 1);
    const double ds = std::hypot(r.ego[i].position.x - r.ego[i - 1].position.x, r.ego[i].position.y - r.ego[i - 1].position.y);
    EXPECT_NEAR(ds, 0.05 * (r.ego[i].velocity + r.ego[i - 1].velocity), 0.05) << "step " << i;
  }
  for (const auto& c : r.cycles) EXPECT_EQ(c.outcome, ff::planner::FunnelOutcome::optimal) << "step " << c.step;
}

TEST(ClosedLoop, ReplansTheRouteAfterLeavingIt) {
  // A car stands in the ego's lane (lanelet 1) and the left lane is free (the parked car there is removed): the ego
  // passes on lanelet 2, off its route, which is planned anew from there (2, then back to 1 and the goal's 3).
  auto s = ff::planner::read_commonroad(ff::test::kScenario);
  std::erase_if(s.obstacles, [](const auto& o) { return o.id == 20 || o.id == 21; });
  auto blocker = s.obstacles.front();  // reuse a valid obstacle record
  blocker.id = 90;
  blocker.role = ff::planner::Obstacle::Role::static_obstacle;
  blocker.type = "parkedVehicle";
  ff::planner::Shape box;
  box.kind = ff::planner::Shape::Kind::rectangle, box.length = 4.5, box.width = 1.8;
  blocker.shape = {box};
  blocker.initial = ff::planner::State{};
  blocker.initial->position = {22.0, 1.75};
  blocker.prediction = ff::planner::Obstacle::Prediction::none;
  blocker.trajectory.clear();
  blocker.occupancies.clear();
  s.obstacles.push_back(blocker);
  auto cfg = ff::planner::PlannerConfig::defaults();
  cfg.evaluation.weights[ff::soa::CostTerm::distance_to_reference] = 0.5;  // let it pass instead of stopping
  const auto r = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  double max_y = 0.0;
  for (const auto& st : r.ego) max_y = std::max(max_y, st.position.y);
  std::printf("status %s (%s), route re-planned %d times, max y %.2f\n", std::string(ff::planner::status_name(r.status)).c_str(),
              r.message.c_str(), r.route_replans, max_y);
  EXPECT_TRUE(r.status == ff::planner::AgentStatus::goal_reached || r.status == ff::planner::AgentStatus::goal_reached_faster)
      << ff::planner::status_name(r.status) << ": " << r.message;
  EXPECT_GT(max_y, 3.5) << "passed in the left lane";
  EXPECT_GE(r.route_replans, 1);
}

TEST(ClosedLoop, ABatchStageReplacesTheKernelAndTheObstacleStage) {
  // A stage that does what the planner does by default (as the CUDA one must) gives the same run, state by state;
  // one that breaks the contract (no screen verdicts) is an error with a message, not a crash.
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  auto cfg = ff::planner::PlannerConfig::defaults();
  cfg.backend = {ff::kernels::Precision::float32, ff::kernels::Isa::scalar};
  const auto plain = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  int calls = 0;
  auto staged = cfg;
  staged.batch_stage = [&](ff::soa::TrajectoryBatch& batch, const ff::kernels::ReferencePathView& path,
                           const ff::kernels::EvaluationSettings& settings, const ff::kernels::ObstacleSteps& obstacles,
                           const ff::kernels::ObstacleCostSettings& os, const ff::kernels::CollisionScreenDisks& screen,
                           std::vector<ff::kernels::ScreenVerdict>& verdicts) {
    ++calls;
    ff::kernels::evaluate(batch, path, settings, cfg.backend);
    ff::kernels::evaluate_obstacle_costs(batch, path, settings, obstacles, os, cfg.backend, nullptr, &screen, &verdicts);
  };
  const auto r = ff::planner::simulate(s, s.planning_problems.front(), staged);
  EXPECT_EQ(r.status, plain.status);
  EXPECT_EQ(calls, static_cast<int>(r.cycles.size()));
  ASSERT_EQ(r.ego.size(), plain.ego.size());
  for (std::size_t i = 0; i < r.ego.size(); ++i) {
    EXPECT_EQ(r.ego[i].position.x, plain.ego[i].position.x) << i;
    EXPECT_EQ(r.ego[i].position.y, plain.ego[i].position.y) << i;
  }
  auto broken = cfg;
  broken.batch_stage = [&](ff::soa::TrajectoryBatch& batch, const ff::kernels::ReferencePathView& path,
                           const ff::kernels::EvaluationSettings& settings, const ff::kernels::ObstacleSteps&,
                           const ff::kernels::ObstacleCostSettings&, const ff::kernels::CollisionScreenDisks&,
                           std::vector<ff::kernels::ScreenVerdict>& verdicts) {
    ff::kernels::evaluate(batch, path, settings, cfg.backend);
    verdicts.clear();  // the funnel then finds verdicts that do not cover the batch
  };
  const auto b = ff::planner::simulate(s, s.planning_problems.front(), broken);
  EXPECT_EQ(b.status, ff::planner::AgentStatus::error) << b.message;
}

TEST(ClosedLoop, ScenarioSideProblemsEndWithAStatusNotACrash) {
  auto s = ff::planner::read_commonroad(ff::test::kScenario);
  const auto cfg = ff::planner::PlannerConfig::defaults();
  // No route: the goal lanelet does not exist in the network any more.
  auto unreachable = s.planning_problems.front();
  unreachable.goals.resize(1);
  unreachable.goals[0].lanelets = {999};
  unreachable.goals[0].position.clear();
  auto r = ff::planner::simulate(s, unreachable, cfg);
  EXPECT_EQ(r.status, ff::planner::AgentStatus::error) << r.message;
  EXPECT_TRUE(r.scenario_side);
  ASSERT_EQ(r.ego.size(), 1u);
  EXPECT_EQ(r.ego[0].time_step, unreachable.initial.time_step);
  // A goal region beside the lanes (a parking strip 10 m off the road): named at once, not driven to.
  auto bay = s.planning_problems.front();
  bay.goals.resize(1);
  bay.goals[0].lanelets.clear();
  ff::planner::Shape strip;
  strip.kind = ff::planner::Shape::Kind::rectangle;
  strip.length = 13.0, strip.width = 0.15, strip.center = {60.0, -10.0};
  bay.goals[0].position = {strip};
  r = ff::planner::simulate(s, bay, cfg);
  EXPECT_EQ(r.status, ff::planner::AgentStatus::error);
  EXPECT_TRUE(r.scenario_side);
  EXPECT_NE(r.message.find("outside the lanelet network"), std::string::npos) << r.message;
  // A scenario time step the grid cannot hold (the planner follows other time steps: 3 s at 0.001 s would need
  // 3001 points).
  auto other_dt = s;
  other_dt.dt = 0.001;
  r = ff::planner::simulate(other_dt, s.planning_problems.front(), cfg);
  EXPECT_EQ(r.status, ff::planner::AgentStatus::error);
  EXPECT_FALSE(r.scenario_side);  // the planner's limit, not the scenario's
  EXPECT_NE(r.message.find("time step"), std::string::npos) << r.message;
  // Starting on an obstacle: collision at the initial step.
  auto on_car = s.planning_problems.front();
  on_car.initial.position = {30.0, 5.25};  // the parked car
  r = ff::planner::simulate(s, on_car, cfg);
  EXPECT_EQ(r.status, ff::planner::AgentStatus::collision) << r.message;
  EXPECT_TRUE(r.scenario_side);
  // The normal run is not scenario-side.
  EXPECT_FALSE(ff::planner::simulate(s, s.planning_problems.front(), cfg).scenario_side);
  // A bad configuration is the caller's error.
  auto bad = cfg;
  bad.level = 12;
  EXPECT_THROW(ff::planner::simulate(s, s.planning_problems.front(), bad), ff::InvalidInput);
}

}  // namespace
