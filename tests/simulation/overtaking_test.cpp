// The paper's cost-weight experiments on the project's overtaking scenarios (data/scenarios, written by
// scripts/make-overtaking-scenarios): a vehicle ahead at a constant 13 m/s on a two-lane road, without and with an
// oncoming vehicle in the left lane; the weights of the paper's table "Cost weight variations".

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "fastfrenet/simulation/closed_loop.hpp"

namespace ff = fastfrenet;
using ff::planner::AgentStatus;
using ff::soa::CostTerm;

namespace {

ff::planner::Scenario load(const std::string& name) {
  std::ifstream in(std::string(FASTFRENET_SOURCE_DIR) + "/data/scenarios/" + name + ".xml");
  std::stringstream text;
  text << in.rdbuf();
  return ff::planner::read_commonroad(text.str());
}

/// The paper's planner settings with the varied weights.
ff::planner::PlannerConfig paper_config(double velocity, double distance, double collision) {
  auto c = ff::planner::PlannerConfig::defaults();
  c.sampling.d_min = -3.5, c.sampling.d_max = 3.5;
  auto& w = c.evaluation.weights;
  w[CostTerm::lateral_jerk] = 0.1;
  w[CostTerm::longitudinal_jerk] = 0.1;
  w[CostTerm::distance_to_reference] = 0.1;
  w[CostTerm::velocity_offset] = velocity;
  w[CostTerm::distance_to_obstacles] = distance;
  w[CostTerm::collision_probability] = collision;
  return c;
}

struct OvertakingRun {
  AgentStatus status;
  double min_lateral_alongside = INFINITY;  ///< m, centre offset while level with the leader (|dx| < a car length)
  double pass_time = INFINITY;               ///< s until the ego's rear is ahead of the leader's front
  double max_y = 0;
  double min_gap_behind = INFINITY;          ///< m, bumper to bumper while behind the leader in its lane
};

OvertakingRun run(const ff::planner::Scenario& s, const ff::planner::PlannerConfig& cfg) {
  const auto r = ff::planner::simulate(s, s.planning_problems.front(), cfg);
  OvertakingRun out{r.status};
  const auto& leader = s.obstacles.front();  // id 10, the vehicle at 13 m/s
  for (const auto& st : r.ego) {
    const auto l = leader.state_at(st.time_step);
    if (!l) continue;
    const double dx = st.position.x - l->position.x;
    if (std::abs(dx) < 4.5) out.min_lateral_alongside = std::min(out.min_lateral_alongside, st.position.y - l->position.y);
    if (dx > 4.5 && !std::isfinite(out.pass_time)) out.pass_time = st.time_step * s.dt;
    out.max_y = std::max(out.max_y, st.position.y);
    if (dx < 0.0 && std::abs(st.position.y - l->position.y) < 1.0)
      out.min_gap_behind = std::min(out.min_gap_behind, -dx - 0.5 * (4.508 + 4.5));
  }
  std::printf("  %-24s lateral alongside %.2f m, passed after %.1f s, max y %.2f, gap behind >= %.1f m (%s)\n",
              std::string(ff::planner::status_name(r.status)).c_str(), out.min_lateral_alongside, out.pass_time,
              out.max_y, out.min_gap_behind, r.message.c_str());
  return out;
}

bool reached(AgentStatus s) {
  return s == AgentStatus::goal_reached || s == AgentStatus::goal_reached_faster || s == AgentStatus::goal_reached_out_of_time;
}

TEST(Overtaking, HigherCollisionProbabilityWeightPassesWider) {
  const auto s = load("ZAM_Overtaking-1_1_T-1");
  std::vector<OvertakingRun> runs;
  for (double w : {2.0, 100.0, 1000.0}) runs.push_back(run(s, paper_config(0.1, 0.0, w)));
  for (const OvertakingRun& r : runs) {
    EXPECT_TRUE(reached(r.status)) << ff::planner::status_name(r.status);
    EXPECT_TRUE(std::isfinite(r.pass_time)) << "every setting overtakes";
  }
  EXPECT_GE(runs[1].min_lateral_alongside, runs[0].min_lateral_alongside - 0.01);
  EXPECT_GE(runs[2].min_lateral_alongside, runs[1].min_lateral_alongside - 0.01);
  EXPECT_GT(runs[2].min_lateral_alongside, runs[0].min_lateral_alongside + 0.1);
}

TEST(Overtaking, HighDistanceToObstacleWeightStaysBehind) {
  const auto s = load("ZAM_Overtaking-1_1_T-1");
  const OvertakingRun r = run(s, paper_config(0.1, 100.0, 2.0));
  EXPECT_FALSE(std::isfinite(r.pass_time)) << "passed the leader after " << r.pass_time << " s";
  EXPECT_NE(r.status, AgentStatus::collision);
}

TEST(Overtaking, OncomingVehicleLowVelocityWeightOvertakesLaterAndNothingCollides) {
  const auto s = load("ZAM_OvertakingOncoming-1_1_T-1");
  std::vector<OvertakingRun> runs;
  for (double w : {0.05, 0.1, 1.0}) runs.push_back(run(s, paper_config(w, 0.0, 100.0)));
  for (const OvertakingRun& r : runs) {
    EXPECT_NE(r.status, AgentStatus::collision);
    EXPECT_TRUE(reached(r.status)) << ff::planner::status_name(r.status);
  }
  // The oncoming vehicle meets the ego after about 12 s: every setting waits for it, the low velocity weight
  // accelerates more slowly afterwards and passes later.
  for (const OvertakingRun& r : runs) {
    EXPECT_GT(r.pass_time, 12.0);
    EXPECT_GT(r.min_gap_behind, 3.0) << "following keeps a gap";
  }
  EXPECT_GE(runs[0].pass_time, runs[1].pass_time);
  EXPECT_GE(runs[1].pass_time, runs[2].pass_time);
  EXPECT_GT(runs[0].pass_time, runs[2].pass_time + 0.5);
}

}  // namespace
