// Multi-agent simulation: agents from recorded drives, agents that see each other (following, collisions judged for
// both), equality with the single-agent closed loop, independence of the thread count, and the input errors.

#include "fastfrenet/simulation/multi_agent.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fastfrenet/funnel/prediction.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/scenario/goal.hpp"
#include "fixtures/road.hpp"
#include "fixtures/scenario.hpp"

namespace ff = fastfrenet;
using ff::planner::AgentStatus;

namespace {

bool reached(AgentStatus s) {
  return s == AgentStatus::goal_reached || s == AgentStatus::goal_reached_faster || s == AgentStatus::goal_reached_out_of_time;
}

/// One straight lane 300 m long (six 50 m lanelets at y = 1.75, no neighbours) and a recorded car (id 50) driving
/// it from x = 20 at 8 m/s for 20 s.
ff::planner::Scenario single_lane() {
  ff::planner::Scenario s;
  s.dt = 0.1;
  s.lanelets = ff::test::straight_lane(1, {0, 50, 100, 150, 200, 250, 300}, 0.0);
  s.obstacles = {ff::test::recorded_car(50, 20.0, 1.75, 8.0, 200)};
  return s;
}

/// An agent on the single lane: from x at v, the goal the last lanelet, any time up to step 400.
ff::planner::AgentSpec lane_agent(ff::planner::ElementId id, double x, double v, double cruise) {
  ff::planner::AgentSpec a;
  a.id = id;
  a.problem.id = id;
  a.problem.initial.position = {x, 1.75}, a.problem.initial.velocity = v;
  a.problem.goals.resize(1);
  a.problem.goals[0].lanelets = {6};
  a.problem.goals[0].time_step = ff::planner::Interval{0, 400};
  a.config = ff::planner::PlannerConfig::defaults();
  a.config.default_speed = cruise;
  return a;
}

TEST(MultiAgent, OneAgentDrivesExactlyAsTheSingleAgentClosedLoop) {
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  const auto cfg = ff::planner::PlannerConfig::defaults();
  const auto single = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  const auto agents = ff::planner::scenario_agents(s, cfg, true, std::vector<ff::planner::ElementId>{});
  ASSERT_EQ(agents.size(), 1u) << "the test scenario's car (3 steps) and pedestrian are no agents";
  const auto multi = ff::planner::simulate_agents(s, agents, 2);
  ASSERT_EQ(multi.results.size(), 1u);
  const auto& r = multi.results[0];
  EXPECT_EQ(r.status, single.status);
  ASSERT_EQ(r.ego.size(), single.ego.size());
  for (std::size_t i = 0; i < r.ego.size(); ++i) {
    EXPECT_EQ(r.ego[i].position.x, single.ego[i].position.x) << "step " << i;
    EXPECT_EQ(r.ego[i].position.y, single.ego[i].position.y) << "step " << i;
    EXPECT_EQ(r.ego[i].velocity, single.ego[i].velocity) << "step " << i;
  }
  EXPECT_EQ(multi.cycles, single.cycles.size());
}

TEST(MultiAgent, ARecordedCarBecomesAnAgentThatDrivesToWhereItsRecordingEnds) {
  const auto s = single_lane();
  const auto base = ff::planner::PlannerConfig::defaults();
  const auto agent = ff::planner::agent_from_obstacle(s, s.obstacles[0], base);
  ASSERT_TRUE(agent.has_value());
  EXPECT_EQ(agent->id, 50u);
  EXPECT_EQ(agent->obstacle, std::optional<ff::planner::ElementId>(50));
  EXPECT_DOUBLE_EQ(agent->config.vehicle.length, 4.5);
  EXPECT_DOUBLE_EQ(agent->config.vehicle.width, 1.8);
  ASSERT_EQ(agent->problem.goals.size(), 1u);
  const auto& goal = agent->problem.goals[0];
  ASSERT_TRUE(goal.time_step.has_value());
  EXPECT_DOUBLE_EQ(goal.time_step->lo, 170.0);  // the recording ends at step 200; 3 s either side
  EXPECT_DOUBLE_EQ(goal.time_step->hi, 230.0);
  // The recording's end satisfies the goal it made.
  ff::planner::State end = s.obstacles[0].trajectory.back();
  EXPECT_TRUE(ff::planner::goal_reached(agent->problem, s, end));
  end.position.x -= 6.0;  // beyond the 10 m box
  EXPECT_FALSE(ff::planner::goal_reached(agent->problem, s, end));

  const auto r = ff::planner::simulate_agents(s, std::span(&*agent, 1), 1);
  const auto& a = r.results[0];
  EXPECT_TRUE(reached(a.status)) << ff::planner::status_name(a.status) << ": " << a.message;
  EXPECT_NEAR(a.ego.back().position.x, 180.0, 6.0);
  EXPECT_NEAR(a.ego.back().position.y, 1.75, 0.5);
}

TEST(MultiAgent, AFollowerSeesTheAgentAheadAndKeepsItsDistance) {
  // One lane, no passing: a slow agent (cruise 5 m/s) 30 m ahead of a fast one (cruise 13 m/s). The follower's
  // behaviour planner must name the leader agent; neither may hit the other.
  auto s = single_lane();
  s.obstacles.clear();
  const std::vector<ff::planner::AgentSpec> agents{lane_agent(7, 40.0, 5.0, 5.0), lane_agent(8, 10.0, 10.0, 13.0)};
  const auto r = ff::planner::simulate_agents(s, agents, 2);
  for (const auto& a : r.results) EXPECT_TRUE(reached(a.status)) << ff::planner::status_name(a.status) << ": " << a.message;
  const auto& lead = r.results[0].ego;
  const auto& follow = r.results[1].ego;
  std::size_t following = 0;
  for (const auto& c : r.results[1].cycles)
    following += c.speed_reason == ff::planner::SpeedReason::following && c.leader == std::optional<ff::planner::ElementId>(7);
  EXPECT_GT(following, r.results[1].cycles.size() / 2) << "the follower follows agent 7 most of the way";
  double min_gap = 1e9;
  for (std::size_t i = 0; i < std::min(lead.size(), follow.size()); ++i)
    min_gap = std::min(min_gap, lead[i].position.x - follow[i].position.x - 4.5);
  EXPECT_GT(min_gap, 2.0) << "bumper to bumper";
  // The follower arrives after the leader: it did not pass through it.
  EXPECT_GE(r.results[1].final_step, r.results[0].final_step);
  std::printf("leader at step %d, follower at step %d, %zu of %zu follower cycles behind agent 7, min gap %.2f m\n",
              r.results[0].final_step, r.results[1].final_step, following, r.results[1].cycles.size(), min_gap);
}

TEST(MultiAgent, AgentsThatMeetCollideBothAndLeave) {
  // Two agents 3 m apart in the same lane at the start: both boxes overlap, both runs end with a collision with
  // the other agent at step 0 (the scenario's fault), and the run stops there.
  auto s = single_lane();
  s.obstacles.clear();
  const std::vector<ff::planner::AgentSpec> agents{lane_agent(7, 40.0, 5.0, 5.0), lane_agent(8, 37.0, 5.0, 5.0)};
  const auto r = ff::planner::simulate_agents(s, agents, 1);
  ASSERT_EQ(r.results.size(), 2u);
  EXPECT_EQ(r.results[0].status, AgentStatus::collision);
  EXPECT_EQ(r.results[1].status, AgentStatus::collision);
  EXPECT_NE(r.results[0].message.find("collision with agent 8"), std::string::npos) << r.results[0].message;
  EXPECT_NE(r.results[1].message.find("collision with agent 7"), std::string::npos) << r.results[1].message;
  EXPECT_TRUE(r.results[0].scenario_side);
  EXPECT_EQ(r.last_step, 0);
}

TEST(MultiAgent, TheRecordedDriveAnAgentReplacesIsNoObstacle) {
  // The recorded car 50 and an agent behind it: with the car as an agent too, the agent behind follows the agent
  // (id 50), not the recording; the recording itself is never hit (it is gone from every check).
  const auto s = single_lane();
  std::vector<ff::planner::AgentSpec> agents{lane_agent(9, 5.0, 8.0, 13.0)};
  agents.push_back(*ff::planner::agent_from_obstacle(s, s.obstacles[0], ff::planner::PlannerConfig::defaults()));
  const auto r = ff::planner::simulate_agents(s, agents, 2);
  for (const auto& a : r.results) {
    EXPECT_NE(a.status, AgentStatus::collision) << a.message;
    EXPECT_EQ(a.message.find("obstacle 50"), std::string::npos) << a.message;
  }
  EXPECT_TRUE(reached(r.results[1].status)) << ff::planner::status_name(r.results[1].status) << ": " << r.results[1].message;
  // The agent behind names agent 50 as its leader (the agent, since the recording is gone from every check).
  std::size_t following_50 = 0;
  for (const auto& c : r.results[0].cycles) following_50 += c.leader == std::optional<ff::planner::ElementId>(50);
  EXPECT_GT(following_50, r.results[0].cycles.size() / 2) << "agent 9 follows agent 50 most of the way";
}

TEST(MultiAgent, ResultsDoNotDependOnTheThreadCount) {
  auto s = single_lane();
  std::vector<ff::planner::AgentSpec> agents{lane_agent(7, 40.0, 5.0, 5.0), lane_agent(8, 10.0, 10.0, 13.0),
                                            lane_agent(9, 70.0, 8.0, 8.0)};
  agents.push_back(*ff::planner::agent_from_obstacle(s, s.obstacles[0], ff::planner::PlannerConfig::defaults()));
  agents.back().problem.initial.position.x = 100.0;  // start it ahead of the others
  for (auto& a : agents) a.config.max_steps = 60;    // 6 s of interaction (the sanitizer build runs this too)
  const auto one = ff::planner::simulate_agents(s, agents, 1);
  const auto two = ff::planner::simulate_agents(s, agents, 2);
  ASSERT_EQ(one.results.size(), two.results.size());
  for (std::size_t a = 0; a < one.results.size(); ++a) {
    EXPECT_EQ(one.results[a].status, two.results[a].status);
    ASSERT_EQ(one.results[a].ego.size(), two.results[a].ego.size()) << "agent " << a;
    for (std::size_t i = 0; i < one.results[a].ego.size(); ++i) {
      EXPECT_EQ(one.results[a].ego[i].position.x, two.results[a].ego[i].position.x);
      EXPECT_EQ(one.results[a].ego[i].velocity, two.results[a].ego[i].velocity);
    }
  }
}

TEST(MultiAgent, WhatCannotBeAnAgentIsNamed) {
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  const auto cfg = ff::planner::PlannerConfig::defaults();
  std::string why;
  const auto& pedestrian = *std::find_if(s.obstacles.begin(), s.obstacles.end(), [](const auto& o) { return o.id == 22; });
  EXPECT_FALSE(ff::planner::agent_from_obstacle(s, pedestrian, cfg, {}, &why).has_value());
  EXPECT_NE(why.find("obstacle 22"), std::string::npos) << why;
  const auto& parked = *std::find_if(s.obstacles.begin(), s.obstacles.end(), [](const auto& o) { return o.id == 20; });
  EXPECT_FALSE(ff::planner::agent_from_obstacle(s, parked, cfg, {}, &why).has_value());
  EXPECT_NE(why.find("not a dynamic obstacle"), std::string::npos) << why;
  const auto& short_drive = *std::find_if(s.obstacles.begin(), s.obstacles.end(), [](const auto& o) { return o.id == 21; });
  EXPECT_FALSE(ff::planner::agent_from_obstacle(s, short_drive, cfg, {}, &why).has_value());
  EXPECT_NE(why.find("too short"), std::string::npos) << why;

  const std::vector<ff::planner::ElementId> unknown{99}, named{22};
  EXPECT_THROW(ff::planner::scenario_agents(s, cfg, true, unknown), ff::InvalidInput);
  try {
    (void)ff::planner::scenario_agents(s, cfg, false, named);
    ADD_FAILURE() << "a pedestrian was accepted as an agent";
  } catch (const ff::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("obstacle 22"), std::string::npos) << e.what();
  }
  auto lane = single_lane();
  lane.obstacles[0].type = "bicycle";  // a recorded drive, but not one for a car's planner
  EXPECT_FALSE(ff::planner::agent_from_obstacle(lane, lane.obstacles[0], cfg, {}, &why).has_value());
  EXPECT_NE(why.find("not a road vehicle"), std::string::npos) << why;
  lane.obstacles[0].type = "car";
  for (auto& st : lane.obstacles[0].trajectory) st.position.x = 20.0;  // standing
  EXPECT_FALSE(ff::planner::agent_from_obstacle(lane, lane.obstacles[0], cfg, {}, &why).has_value());
  EXPECT_NE(why.find("moves less than"), std::string::npos) << why;
  auto agents = ff::planner::scenario_agents(s, cfg, true);
  agents.push_back(agents.front());
  EXPECT_THROW(ff::planner::simulate_agents(s, agents), ff::InvalidInput);
}

TEST(MultiAgent, TheEgosCopyAmongTheObstaclesIsNoSecondAgent) {
  auto s = single_lane();
  ff::planner::PlanningProblem p;
  p.id = 1;
  p.initial = *s.obstacles[0].initial;  // the recorded car is the ego's copy
  p.goals.resize(1);
  p.goals[0].lanelets = {6};
  p.goals[0].time_step = ff::planner::Interval{0, 400};
  s.planning_problems = {p};
  const auto agents = ff::planner::scenario_agents(s, ff::planner::PlannerConfig::defaults(), true);
  ASSERT_EQ(agents.size(), 1u);
  EXPECT_EQ(agents[0].id, 1u);
  const std::vector<ff::planner::ElementId> copy{50};
  EXPECT_THROW(ff::planner::scenario_agents(s, ff::planner::PlannerConfig::defaults(), true, copy), ff::InvalidInput);
}

TEST(Prediction, APlanPredictsItsStatesThenItsLastVelocity) {
  std::vector<ff::planner::CartesianState> plan;
  for (int i = 0; i < 5; ++i) plan.push_back({2.0 * i, 1.0, 0.0, 20.0, 0.0, 0.0});
  const ff::planner::UncertaintyModel u;
  const auto p = ff::planner::predict_along_plan(plan, 2, 6, 0.1, u);
  ASSERT_EQ(p.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    ASSERT_TRUE(p[i].has_value());
    EXPECT_NEAR(p[i]->position.x, 2.0 * (2 + static_cast<double>(i)), 1e-12) << i;  // plan, then 20 m/s x 0.1 s
    EXPECT_DOUBLE_EQ(p[i]->position.y, 1.0);
    const double sl = u.sigma0 + u.growth * 0.1 * static_cast<double>(i);
    EXPECT_NEAR(p[i]->cov_xx, sl * sl, 1e-12);
    EXPECT_GT(p[i]->cov_yy, 0.0);
  }
  EXPECT_THROW(ff::planner::predict_along_plan(plan, 5, 3, 0.1, u), ff::InvalidInput);
}

}  // namespace
