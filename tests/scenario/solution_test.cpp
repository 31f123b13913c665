#include "fastfrenet/scenario/solution.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <pugixml.hpp>

#include "fastfrenet/kernels/errors.hpp"
#include "fixtures/scenario.hpp"

namespace ff = fastfrenet;

namespace {

TEST(Solution, WritesKsTrajectoriesWithTheBenchmarkId) {
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  ff::planner::SolutionTrajectory t;
  t.planning_problem = 30;
  for (int k = 0; k < 5; ++k) t.states.push_back({k, 2.0 + 0.8 * k, 1.75 - 0.1 * k, 0.01 * k, 8.0 + 0.25 * k, 0.05 * k});
  const std::string xml = ff::planner::write_solution(s, std::span(&t, 1), "SM1", 0.5);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(xml.c_str()));
  const auto root = doc.child("CommonRoadSolution");
  EXPECT_STREQ(root.attribute("benchmark_id").value(), "KS2:SM1:ZAM_FastFrenetTest-1_1_T-1:2020a");
  EXPECT_DOUBLE_EQ(root.attribute("computation_time").as_double(), 0.5);
  const auto traj = root.child("ksTrajectory");
  EXPECT_EQ(traj.attribute("planningProblem").as_int(), 30);
  int n = 0;
  for (auto st : traj.children("ksState")) {
    // Every field read back as written (17 significant digits: exact).
    const auto& w = t.states[static_cast<std::size_t>(n)];
    EXPECT_EQ(st.child("time").text().as_int(), w.time_step);
    EXPECT_EQ(st.child("x").text().as_double(), w.x);
    EXPECT_EQ(st.child("y").text().as_double(), w.y);
    EXPECT_EQ(st.child("steeringAngle").text().as_double(), w.steering_angle);
    EXPECT_EQ(st.child("velocity").text().as_double(), w.velocity);
    EXPECT_EQ(st.child("orientation").text().as_double(), w.orientation);
    ++n;
  }
  EXPECT_EQ(n, 5);
}

TEST(Solution, EscapesXmlSpecialCharactersOfTheIds) {
  // A benchmark id from a hostile file: the document stays well-formed and reads back to the same id.
  auto s = ff::planner::read_commonroad(ff::test::kScenario);
  s.benchmark_id = "A&B<\"x'>";
  ff::planner::SolutionTrajectory t{30, {{0, 2.0, 1.75, 0.0, 8.0, 0.0}, {1, 2.8, 1.75, 0.0, 8.0, 0.0}}};
  const std::string xml = ff::planner::write_solution(s, std::span(&t, 1), "SM1", 0.5);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(xml.c_str())) << xml;
  EXPECT_STREQ(doc.child("CommonRoadSolution").attribute("benchmark_id").value(), "KS2:SM1:A&B<\"x'>:2020a");
}

TEST(Solution, RejectsWhatCommonRoadWouldNotAccept) {
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  ff::planner::SolutionTrajectory t;
  t.planning_problem = 99;
  t.states = {{0, 0, 0, 0, 1, 0}};
  EXPECT_THROW(ff::planner::write_solution(s, std::span(&t, 1), "SM1", 0.1), ff::InvalidInput);
  t.planning_problem = 30;
  EXPECT_NO_THROW(ff::planner::write_solution(s, std::span(&t, 1), "SM1", 0.1));
  EXPECT_THROW(ff::planner::write_solution(s, std::span(&t, 1), "XX9", 0.1), ff::InvalidInput);
  // CommonRoad's reader: "computation_time needs to be positive!"
  EXPECT_THROW(ff::planner::write_solution(s, std::span(&t, 1), "SM1", 0.0), ff::InvalidInput);
  EXPECT_THROW(ff::planner::write_solution(s, std::span(&t, 1), "SM1", std::nan("")), ff::InvalidInput);
  t.states.push_back({2, 1, 0, 0, 1, 0});  // a gap in time
  EXPECT_THROW(ff::planner::write_solution(s, std::span(&t, 1), "SM1", 0.1), ff::InvalidInput);
  t.states = {{0, std::nan(""), 0, 0, 1, 0}};
  EXPECT_THROW(ff::planner::write_solution(s, std::span(&t, 1), "SM1", 0.1), ff::InvalidInput);
}

}  // namespace
