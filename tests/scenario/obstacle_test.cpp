#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/scenario/goal.hpp"
#include "fastfrenet/scenario/scenario.hpp"
#include "fixtures/scenario.hpp"

namespace ff = fastfrenet;
using ff::planner::Obstacle;
using ff::planner::Shape;

namespace {

// The test scenario plus a vehicle whose initial position is uncertain (a circle of radius 1 around (60, 5)) and
// whose prediction is an occupancy set: a rectangle at step 1, a circle over steps 2-4.
const std::string kUncertain = R"(<dynamicObstacle id="23">
    <type>car</type>
    <shape><rectangle><length>4</length><width>2</width></rectangle></shape>
    <initialState><position><circle><radius>1</radius><center><x>60</x><y>5</y></center></circle></position>
      <orientation><exact>0</exact></orientation><time><exact>0</exact></time><velocity><exact>5</exact></velocity></initialState>
    <occupancySet>
      <occupancy><shape><rectangle><length>6</length><width>3</width><orientation>0</orientation><center><x>61</x><y>5</y></center></rectangle></shape>
        <time><exact>1</exact></time></occupancy>
      <occupancy><shape><circle><radius>4</radius><center><x>63</x><y>5</y></center></circle></shape>
        <time><intervalStart>2</intervalStart><intervalEnd>4</intervalEnd></time></occupancy>
    </occupancySet>
  </dynamicObstacle>
  <planningProblem id="30">)";

ff::planner::Scenario scenario() {
  std::string xml = ff::test::kScenario;
  const std::string anchor = "<planningProblem id=\"30\">";
  xml.replace(xml.find(anchor), anchor.size(), kUncertain);
  return ff::planner::read_commonroad(xml);
}

const Obstacle& obstacle(const ff::planner::Scenario& s, ff::planner::ElementId id) {
  for (const Obstacle& o : s.obstacles)
    if (o.id == id) return o;
  throw std::runtime_error("no obstacle " + std::to_string(id));
}

TEST(Obstacle, LifetimeFollowsCommonRoad) {
  const auto s = scenario();
  const Obstacle& parked = obstacle(s, 20);  // static: always there
  EXPECT_TRUE(parked.exists_at(0) && parked.exists_at(1000));
  EXPECT_FALSE(parked.last_step());
  const Obstacle& car = obstacle(s, 21);  // trajectory to step 2
  EXPECT_EQ(car.first_step(), 0);
  EXPECT_EQ(*car.last_step(), 2);
  EXPECT_TRUE(car.exists_at(2));
  EXPECT_FALSE(car.exists_at(3));
  EXPECT_FALSE(car.exists_at(-1));
  const Obstacle& walker = obstacle(s, 22);  // no prediction: only its initial step
  EXPECT_TRUE(walker.exists_at(0));
  EXPECT_FALSE(walker.exists_at(1));
  EXPECT_EQ(*obstacle(s, 23).last_step(), 4);  // the end of its last occupancy interval
}

TEST(Obstacle, StatesAtTimeSteps) {
  const auto s = scenario();
  const Obstacle& car = obstacle(s, 21);
  EXPECT_DOUBLE_EQ(car.state_at(0)->position.x, 10.0);
  EXPECT_DOUBLE_EQ(car.state_at(2)->position.x, 12.0);
  EXPECT_FALSE(car.state_at(3));
  EXPECT_DOUBLE_EQ(obstacle(s, 20).state_at(50)->position.x, 30.0);
  EXPECT_FALSE(obstacle(s, 23).state_at(2));  // the occupancy set has no states
}

TEST(Obstacle, OccupancyPlacesTheShapeAtTheState) {
  const auto s = scenario();
  const auto occ = obstacle(s, 21).occupancy_at(1);
  ASSERT_EQ(occ.size(), 1u);
  EXPECT_EQ(occ[0].kind, Shape::Kind::rectangle);
  EXPECT_DOUBLE_EQ(occ[0].center.x, 11.0);
  EXPECT_DOUBLE_EQ(occ[0].center.y, 1.75);
  EXPECT_TRUE(ff::planner::shape_contains(occ[0], {13.2, 2.6}));   // inside the 4.5 x 1.8 body
  EXPECT_FALSE(ff::planner::shape_contains(occ[0], {13.3, 1.75}));  // just ahead of it
  EXPECT_TRUE(obstacle(s, 21).occupancy_at(3).empty());
}

TEST(Obstacle, OccupancySetsAndUncertainStatesGiveEnclosingRegions) {
  const auto s = scenario();
  const Obstacle& o = obstacle(s, 23);
  ASSERT_EQ(o.occupancies.size(), 2u);
  EXPECT_DOUBLE_EQ(o.occupancies[1].time.lo, 2.0);
  EXPECT_DOUBLE_EQ(o.occupancies[1].time.hi, 4.0);
  ASSERT_EQ(o.occupancy_at(1).size(), 1u);
  EXPECT_EQ(o.occupancy_at(1)[0].kind, Shape::Kind::rectangle);
  for (int k = 2; k <= 4; ++k) EXPECT_DOUBLE_EQ(o.occupancy_at(k).at(0).radius, 4.0) << k;
  EXPECT_TRUE(o.occupancy_at(5).empty());

  // Initial state: the centre is anywhere in a circle of radius 1, the body reaches sqrt(2^2 + 1^2) from it.
  const auto& init = *o.initial;
  ASSERT_EQ(init.position_region.size(), 1u);
  EXPECT_DOUBLE_EQ(init.position.x, 60.0);
  const auto occ = o.occupancy_at(0);
  ASSERT_EQ(occ.size(), 1u);
  EXPECT_EQ(occ[0].kind, Shape::Kind::circle);
  EXPECT_NEAR(occ[0].radius, 1.0 + std::sqrt(5.0), 1e-12);
  // Enclosing: every corner of the body, with its centre anywhere on the region's boundary, is inside.
  for (int a = 0; a < 16; ++a) {
    const double ang = a * 2.0 * M_PI / 16, cx = 60.0 + std::cos(ang), cy = 5.0 + std::sin(ang);
    for (const auto& [dx, dy] : {std::pair{2.0, 1.0}, {2.0, -1.0}, {-2.0, 1.0}, {-2.0, -1.0}})
      EXPECT_TRUE(ff::planner::shape_contains(occ[0], {cx + dx, cy + dy}));
  }
}

TEST(Obstacle, OccupancyWithoutTimeIsAnError) {
  std::string xml = ff::test::kScenario;
  const std::string anchor = "<planningProblem id=\"30\">";
  std::string bad = kUncertain;
  bad.replace(bad.find("<time><exact>1</exact></time>"), 29, "");
  xml.replace(xml.find(anchor), anchor.size(), bad);
  try {
    ff::planner::read_commonroad(xml);
    FAIL() << "no error";
  } catch (const ff::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("missing <time>"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("line"), std::string::npos) << e.what();
  }
}

}  // namespace
