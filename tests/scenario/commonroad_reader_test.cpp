#include "fastfrenet/scenario/scenario.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "fastfrenet/kernels/errors.hpp"
#include "fixtures/scenario.hpp"

namespace ff = fastfrenet;
using ff::planner::Obstacle;
using ff::planner::read_commonroad;

namespace {

using fastfrenet::test::kScenario;

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return s.replace(p, from.size(), to);
}

std::string error_of(const std::string& xml) {
  try {
    read_commonroad(xml);
  } catch (const ff::InvalidInput& e) {
    return e.what();
  }
  return "no error";
}

/// The document is rejected with an error that contains `fragment`.
void expect_error(const std::string& xml, const std::string& fragment) {
  const std::string e = error_of(xml);
  EXPECT_NE(e.find(fragment), std::string::npos) << "expected '" << fragment << "', got: " << e;
}

TEST(CommonRoadReader, ReadsRoadNetworkObstaclesAndPlanningProblem) {
  const auto s = read_commonroad(kScenario);
  EXPECT_EQ(s.version, "2020a");
  EXPECT_EQ(s.benchmark_id, "ZAM_FastFrenetTest-1_1_T-1");
  EXPECT_DOUBLE_EQ(s.dt, 0.1);
  ASSERT_EQ(s.lanelets.size(), 3u);
  const auto* l1 = s.lanelet(1);
  ASSERT_NE(l1, nullptr);
  EXPECT_EQ(l1->center.size(), 2u);
  EXPECT_DOUBLE_EQ(l1->center[1].x, 50.0);
  EXPECT_DOUBLE_EQ(l1->center[1].y, 1.75);  // the z of a 3D point is read and ignored
  EXPECT_EQ(l1->successors, std::vector<ff::planner::ElementId>{3});
  ASSERT_TRUE(l1->adjacent_left);
  EXPECT_EQ(l1->adjacent_left->id, 2);
  EXPECT_TRUE(l1->adjacent_left->same_direction);
  EXPECT_EQ(l1->types, std::vector<std::string>{"urban"});
  ASSERT_EQ(s.traffic_signs.size(), 1u);
  const std::vector<ff::planner::ElementId> on1{1}, on2{2}, both{1, 2};
  EXPECT_DOUBLE_EQ(*s.speed_limit(on1), 13.89);  // ZAM: MAX_SPEED is sign 274
  EXPECT_FALSE(s.speed_limit(on2));
  EXPECT_DOUBLE_EQ(*s.speed_limit(both), 13.89);
  EXPECT_EQ(s.count(Obstacle::Role::static_obstacle), 1u);
  EXPECT_EQ(s.count(Obstacle::Role::dynamic_obstacle), 2u);
  const Obstacle& car = s.obstacles[1];
  EXPECT_EQ(car.type, "car");
  EXPECT_EQ(car.prediction, Obstacle::Prediction::trajectory);
  ASSERT_EQ(car.trajectory.size(), 2u);  // the repeated initial state is dropped
  EXPECT_EQ(car.trajectory[0].time_step, 1);
  EXPECT_DOUBLE_EQ(car.trajectory[1].velocity, 10.0);  // an interval is read as its midpoint
  EXPECT_EQ(s.obstacles[2].prediction, Obstacle::Prediction::none);
  EXPECT_EQ(s.obstacles[2].shape[0].kind, ff::planner::Shape::Kind::circle);
  ASSERT_EQ(s.planning_problems.size(), 1u);
  const auto& p = s.planning_problems[0];
  EXPECT_EQ(p.id, 30);
  EXPECT_DOUBLE_EQ(p.initial.velocity, 8.0);
  ASSERT_EQ(p.goals.size(), 2u);
  EXPECT_EQ(p.goals[0].lanelets, std::vector<ff::planner::ElementId>{3});
  EXPECT_TRUE(p.goals[0].time_step->contains(40) && p.goals[0].time_step->contains(60));
  EXPECT_FALSE(p.goals[0].time_step->contains(61));
  EXPECT_DOUBLE_EQ(p.goals[0].velocity->lo, 5.0);
  ASSERT_EQ(p.goals[1].position.size(), 1u);
  EXPECT_DOUBLE_EQ(p.goals[1].position[0].center.x, 70.0);
  EXPECT_DOUBLE_EQ(p.goals[1].orientation->hi, 0.5);
  // What was repaired is reported with its line.
  bool dropped = false, no_prediction = false, midpoint = false;
  for (const auto& w : s.warnings) {
    dropped |= w.find("repeats the initial state") != std::string::npos;
    no_prediction |= w.find("without prediction") != std::string::npos;
    midpoint |= w.find("midpoint") != std::string::npos;
    EXPECT_EQ(w.rfind("line ", 0), 0u) << w;
  }
  EXPECT_TRUE(dropped && no_prediction && midpoint);
}

TEST(CommonRoadReader, LaneletLookupByIdSurvivesChangesToTheLaneletList) {
  // The reader indexes the lanelets by id; a list changed afterwards (a lanelet added, the order reversed, one
  // removed) gives the same answers as a search, before and after index_lanelets().
  auto s = read_commonroad(kScenario);
  ASSERT_EQ(s.lanelet_index.size(), s.lanelets.size());
  auto expect_search_answers = [&](const char* when) {
    for (const ff::planner::ElementId id : {1, 2, 3, 4, 99}) {
      const ff::planner::Lanelet* found = nullptr;
      for (const auto& l : s.lanelets)
        if (l.id == id && found == nullptr) found = &l;
      EXPECT_EQ(s.lanelet(id), found) << when << ", id " << id;
    }
  };
  expect_search_answers("as read");
  ff::planner::Lanelet extra = s.lanelets.front();
  extra.id = 99;
  s.lanelets.push_back(extra);
  expect_search_answers("one added");
  std::reverse(s.lanelets.begin(), s.lanelets.end());
  expect_search_answers("reversed");
  s.lanelets.pop_back();
  expect_search_answers("one removed");
  s.index_lanelets();
  expect_search_answers("indexed again");
  EXPECT_EQ(s.lanelet_index.size(), s.lanelets.size());
}

TEST(CommonRoadReader, Reads2018bObstaclesAndSpeedLimits) {
  std::string xml = replaced(kScenario, "commonRoadVersion=\"2020a\"", "commonRoadVersion=\"2018b\"");
  xml = replaced(xml, "<laneletType>urban</laneletType>", "<speedLimit>13.89</speedLimit>");
  xml = replaced(xml, "<staticObstacle id=\"20\">\n    <type>parkedVehicle</type>",
                 "<obstacle id=\"20\">\n    <role>static</role><type>parkedVehicle</type>");
  xml = replaced(xml, "</staticObstacle>", "</obstacle>");
  const auto s = read_commonroad(xml);
  EXPECT_EQ(s.version, "2018b");
  EXPECT_DOUBLE_EQ(*s.lanelet(1)->speed_limit, 13.89);
  EXPECT_EQ(s.count(Obstacle::Role::static_obstacle), 1u);
  EXPECT_EQ(s.lanelet(1)->traffic_signs.size(), 1u);  // a 2020a element some 2018b test files carry
}

TEST(CommonRoadReader, SpeedValuesWithUnitsAreReadLeniently) {
  const auto s = read_commonroad(replaced(kScenario, "<additionalValue>13.89</additionalValue>",
                                          "<additionalValue>50kmh</additionalValue>"));
  const std::vector<ff::planner::ElementId> on1{1};
  EXPECT_NEAR(*s.speed_limit(on1), 50.0 / 3.6, 1e-12);
  EXPECT_FALSE(s.warnings.empty());
  EXPECT_EQ(s.max_speed_sign_id(), "274");
}

TEST(CommonRoadReader, TrafficLightColourFollowsItsCycle) {
  const std::string light = R"(<trafficLight id="101"><cycle>
      <cycleElement><duration>20</duration><color>red</color></cycleElement>
      <cycleElement><duration>5</duration><color>redYellow</color></cycleElement>
      <cycleElement><duration>30</duration><color>green</color></cycleElement>
      <timeOffset>10</timeOffset></cycle></trafficLight>
  <staticObstacle id="20">)";
  const auto s = read_commonroad(replaced(kScenario, "<staticObstacle id=\"20\">", light));
  ASSERT_EQ(s.traffic_lights.size(), 1u);
  using C = ff::planner::TrafficLight::Color;
  const auto& tl = s.traffic_lights[0];
  EXPECT_EQ(tl.color_at(10), C::red);
  EXPECT_EQ(tl.color_at(29), C::red);
  EXPECT_EQ(tl.color_at(30), C::red_yellow);
  EXPECT_EQ(tl.color_at(35), C::green);
  EXPECT_EQ(tl.color_at(64), C::green);
  EXPECT_EQ(tl.color_at(65), C::red);  // the 55-step cycle repeats from the offset
  EXPECT_EQ(tl.color_at(9), C::green);  // before the offset the cycle runs backwards in time
}

TEST(CommonRoadReader, BadDocumentsGiveErrorsThatNameTheProblemAndLine) {
  expect_error(kScenario.substr(0, kScenario.size() / 2), "malformed XML");
  expect_error("<foo/>", "no <commonRoad> root");
  expect_error(replaced(kScenario, "commonRoadVersion=\"2020a\"", "commonRoadVersion=\"2017a\""),
               "version '2017a' is not supported");
  const std::string bad_number = error_of(replaced(kScenario, "<radius>0.4</radius>", "<radius>0.4m</radius>"));
  EXPECT_NE(bad_number.find("radius '0.4m' is not a number"), std::string::npos) << bad_number;
  EXPECT_NE(bad_number.find("line 42"), std::string::npos) << bad_number;  // where <radius> is in kScenario
  expect_error(replaced(kScenario, "<lanelet id=\"2\">", "<lanelet id=\"1\">"), "duplicate id 1");
  expect_error(replaced(kScenario, "<successor ref=\"3\"/>", "<successor ref=\"9\"/>"),
               "references unknown successor lanelet 9");
  expect_error(replaced(kScenario, "<lanelet ref=\"3\"/>", "<lanelet ref=\"7\"/>"),
               "goal references unknown lanelet 7");
  expect_error(replaced(kScenario, "<time><exact>1</exact></time>", "<time><exact>1.5</exact></time>"),
               "time step must be an integer");
  expect_error(replaced(kScenario, "<point><x>0</x><y>7</y></point><point><x>50</x><y>7</y></point>",
               "<point><x>0</x><y>7</y></point>"),
               "bounds need at least 2 points");
  // Found by the fuzzer: ids and time steps beyond the integer range (converting them was undefined behaviour).
  expect_error(replaced(kScenario, "<successor ref=\"3\"/>", "<successor ref=\"3e62\"/>"), "ref must be an integer in");
  expect_error(replaced(kScenario, "<time><exact>1</exact></time>", "<time><exact>1e12</exact></time>"),
               "time step must be an integer in");
  EXPECT_THROW(ff::planner::read_commonroad_file("/nonexistent/scenario.xml"), ff::InvalidInput);
}

TEST(CommonRoadReader, RejectsWhatTheChecksCannotUseAndSizesBeyondItsLimits) {
  // Issue 18: an obstacle of 1e19 m was missed by the collision check, a polygon of three identical points was
  // read and failed in the simulation, coordinates of 1e12 m made the reference fit allocate gigabytes.
  const std::string car = "<rectangle><length>4.5</length><width>1.8</width></rectangle>";
  expect_error(replaced(kScenario, car, "<rectangle><length>1e19</length><width>1.8</width></rectangle>"),
               "at most 1e4 m");
  expect_error(replaced(kScenario, "<circle><radius>0.4</radius></circle>", "<circle><radius>2e4</radius></circle>"),
               "radius must be at most 1e4 m");
  const std::string same = "<point><x>1</x><y>1</y></point>";
  expect_error(replaced(kScenario, car, "<polygon>" + same + same + same + "</polygon>"),
               "3 distinct points that enclose an area, got 1 distinct");
  expect_error(replaced(kScenario, car,
                        "<polygon><point><x>0</x><y>0</y></point><point><x>1</x><y>1</y></point>"
                        "<point><x>2</x><y>2</y></point></polygon>"),
               "area 0");
  auto circle_polygon = [](int points) {  // points on a unit circle
    std::string p = "<polygon>";
    for (int i = 0; i < points; ++i)
      p += "<point><x>" + std::to_string(std::cos(i * 0.00628)) + "</x><y>" + std::to_string(std::sin(i * 0.00628)) + "</y></point>";
    return p + "</polygon>";
  };
  expect_error(replaced(kScenario, car, circle_polygon(1001)), "at most 1000 points, got 1001");
  expect_error(replaced(kScenario, "<point><x>0</x><y>7</y></point>", "<point><x>1e12</x><y>7</y></point>"),
               "beyond +-2e7 m");
  // Speed limits of 0 or less (the ego crawled into a parked car): rejected, naming the sign.
  expect_error(replaced(kScenario, "<additionalValue>13.89</additionalValue>", "<additionalValue>0</additionalValue>"),
               "the maximum-speed sign 274 has the value 0 (must be > 0)");
  expect_error(replaced(kScenario, "<additionalValue>13.89</additionalValue>", "<additionalValue>-5</additionalValue>"),
               "must be > 0");
  // The limits are far from real files: a polygon of 1000 points is read.
  EXPECT_EQ(error_of(replaced(kScenario, car, circle_polygon(1000))), "no error");
}

TEST(CommonRoadReader, MissingGoalStatesAreReadAndReported) {
  std::string xml = kScenario;
  const auto a = xml.find("<goalState>"), b = xml.rfind("</goalState>") + std::string("</goalState>").size();
  xml.erase(a, b - a);
  const auto s = read_commonroad(xml);
  EXPECT_TRUE(s.planning_problems[0].goals.empty());
  bool reported = false;
  for (const auto& w : s.warnings) reported |= w.find("without goal states") != std::string::npos;
  EXPECT_TRUE(reported);
}

}  // namespace
