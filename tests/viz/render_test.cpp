// Pictures of a planning cycle: what is drawn where, the GIF file, and bad arguments.

#include "fastfrenet/viz/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/viz/gif_writer.hpp"
#include "fixtures/scenario.hpp"
#include "fixtures/shared_scenarios.hpp"

namespace ff = fastfrenet;

namespace {

std::uint32_t rgb(std::uint32_t p) { return p & 0xffffff; }

TEST(Render, DrawsTheAgentsOfAMultiAgentStepAndHidesTheDrivesTheyReplace) {
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  ff::planner::Peer agent;
  agent.now.position = {40.0, 1.75};
  agent.prediction.id = 7, agent.prediction.length = 4.5, agent.prediction.width = 1.8;
  for (int i = 0; i < 5; ++i) {
    ff::planner::PredictedState st;
    st.position = {40.0 + 5.0 * i, 1.75};
    agent.prediction.states.push_back(st);
  }
  const std::vector<ff::planner::Peer> agents{agent};
  const std::vector<ff::planner::ElementId> replaced{20};  // the parked car at (30, 5.25)
  const ff::planner::AgentsStepView step{0, agents, replaced};
  const ff::planner::Point2 centre{35.0, 3.0};
  auto f = ff::viz::scene_from_agents(step, s, centre);
  EXPECT_FALSE(f.draw_ego);
  ASSERT_EQ(f.agents.size(), 1u);
  EXPECT_EQ(f.agents[0].plan.size(), 5u);
  const ff::viz::RenderOptions o;
  const double scale = o.width / o.view_width;
  auto pixel = [&](const ff::viz::Image& img, double x, double y) {
    const int px = o.width / 2 + static_cast<int>(std::lround((x - centre.x) * scale));
    const int py = o.height / 2 - static_cast<int>(std::lround((y - centre.y) * scale));
    return rgb(img.pixels[static_cast<std::size_t>(py) * o.width + px]);
  };
  const auto img = ff::viz::render(f, o);
  const std::uint32_t a = pixel(img, 39.0, 2.2);  // inside the agent's box, off its plan line
  EXPECT_GT((a >> 8) & 0xff, 130u);
  EXPECT_LT((a >> 16) & 0xff, 60u);
  EXPECT_EQ(pixel(img, 30.0, 5.25), 0xccccccu) << "the replaced parked car is not drawn: road";
  f.hidden.clear();
  const std::uint32_t parked = pixel(ff::viz::render(f, o), 30.0, 5.25);
  EXPECT_GT(parked & 0xff, 150u) << "drawn (blue) when not replaced";
}

TEST(Render, DrawsTheEgoTheRoadAndTheTrajectoriesOfACycle) {
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  const auto& problem = s.planning_problems.front();
  const auto cfg = ff::planner::PlannerConfig::defaults();
  std::vector<ff::viz::SceneFrame> frames;
  std::size_t sampled = 0;
  ff::planner::simulate(s, problem, cfg, [&](const ff::planner::CycleView& c) {
    if (frames.empty()) frames.push_back(ff::viz::scene_from_cycle(c, s, problem, cfg.vehicle)), sampled = c.record.trajectories;
  });
  ASSERT_EQ(frames.size(), 1u);
  const auto& f = frames[0];
  // Every sampled trajectory of level 2: 8 end times x 10 speeds x 9 or 10 offsets (the ego's own offset is one
  // more unless it is on the grid).
  EXPECT_TRUE(sampled == 800u || sampled == 720u) << sampled;
  EXPECT_EQ(f.samples.size(), sampled);
  EXPECT_EQ(f.chosen.size(), cfg.evaluation.grid.points);
  EXPECT_FALSE(f.predictions.empty());
  EXPECT_NEAR(f.chosen.front().x, problem.initial.position.x, 1e-6);  // the chosen trajectory starts at the ego
  ff::viz::RenderOptions o;
  o.framing = ff::viz::RenderOptions::Framing::look_ahead;
  o.look_ahead = 0.0;  // the ego in the centre
  const auto img = ff::viz::render(f, o);
  ASSERT_EQ(img.pixels.size(), static_cast<std::size_t>(o.width) * o.height);
  // The ego's box is filled at the picture's centre (a little behind the centre point, off the trajectory line).
  const double scale = o.width / o.view_width;
  const int cx = o.width / 2 - static_cast<int>(1.5 * scale), cy = o.height / 2 - static_cast<int>(0.4 * scale);
  EXPECT_EQ(rgb(img.pixels[static_cast<std::size_t>(cy) * o.width + cx]), 0xd94019u);
  // Road grey 20 m ahead near the left lane's edge (y = 6.5, beyond every sampled offset), background far outside.
  const int rx = o.width / 2 + static_cast<int>(20 * scale);
  EXPECT_EQ(rgb(img.pixels[static_cast<std::size_t>(o.height / 2 - static_cast<int>(4.75 * scale)) * o.width + rx]), 0xccccccu);
  EXPECT_EQ(rgb(img.pixels[static_cast<std::size_t>(o.height - 60) * o.width + o.width - 10]), 0xf5f5f0u);
  // Green (cheap) and grey (infeasible) trajectories are somewhere.
  std::size_t green = 0;
  for (auto p : img.pixels) green += ((p >> 8) & 0xff) > 150 && ((p >> 16) & 0xff) < 120 && (p & 0xff) < 120;
  EXPECT_GT(green, 500u);
  const auto half = ff::viz::downsample(img, 2);
  EXPECT_EQ(half.width, o.width / 2);
  EXPECT_EQ(half.height, o.height / 2);

  const auto dir = std::filesystem::temp_directory_path() / "fastfrenet-render-test";
  std::filesystem::create_directories(dir);
  ff::viz::write_png(img, (dir / "cycle.png").string());
  {
    ff::viz::GifWriter gif((dir / "run.gif").string(), half.width, half.height, 10);
    gif.add(half);
    gif.add(half);
    EXPECT_EQ(gif.frames(), 2);
    EXPECT_THROW(gif.add(img), ff::InvalidInput);  // wrong size
    gif.close();
  }
  std::ifstream png(dir / "cycle.png", std::ios::binary), gif(dir / "run.gif", std::ios::binary);
  char head[6] = {};
  png.read(head, 4);
  EXPECT_EQ(std::string(head + 1, 3), "PNG");
  gif.read(head, 6);
  EXPECT_EQ(std::string(head, 6), "GIF89a");
  EXPECT_GT(std::filesystem::file_size(dir / "run.gif"), 1000u);
  EXPECT_THROW(ff::viz::write_png(img, "/nonexistent-dir/x.png"), ff::InvalidInput);
  EXPECT_THROW(ff::viz::GifWriter("/nonexistent-dir/x.gif", 10, 10), ff::InvalidInput);
  EXPECT_THROW(ff::viz::render(ff::viz::SceneFrame{}), ff::InvalidInput);
}

TEST(Render, TheFirstCycleOfEverySharedScenarioFramesTheEgoAndItsTrajectories) {
  // Issue 17: the view was put 25 m ahead along the heading and 34 m tall, so for a northbound ego the ego and its
  // trajectories left the picture. Judged on the frame geometry (view_window), for every heading of real maps.
  if (!ff::test::have_shared_scenarios()) GTEST_SKIP() << "no shared scenarios";
  auto cfg = ff::planner::PlannerConfig::defaults();
  cfg.max_steps = 1;  // the first cycle only
  const ff::viz::RenderOptions o;
  std::size_t framed = 0, headings_off_axis = 0;
  ff::test::for_each_shared_scenario([&](const std::string& name, const ff::planner::Scenario& s) {
    for (const auto& problem : s.planning_problems) {
      std::optional<ff::viz::SceneFrame> frame;
      ff::planner::simulate(s, problem, cfg, [&](const ff::planner::CycleView& c) {
        if (!frame) frame = ff::viz::scene_from_cycle(c, s, problem, cfg.vehicle);
      });
      if (!frame) continue;  // no cycle ran (a scenario-side start)
      const auto view = ff::viz::view_window(*frame, o);
      for (const auto& p : ff::viz::box_corners(frame->ego, frame->ego_length, frame->ego_width))
        EXPECT_TRUE(view.contains(p)) << name << " #" << problem.id << ": the ego's corner (" << p.x << ", " << p.y << ")";
      for (const auto& p : frame->chosen) EXPECT_TRUE(view.contains(p)) << name << ": the chosen trajectory";
      std::size_t outside = 0;
      for (const auto& sp : frame->samples)
        for (const auto& p : sp.points) outside += !view.contains(p);
      EXPECT_EQ(outside, 0u) << name << ": sampled points outside the picture";
      ++framed;
      const double c = std::abs(std::cos(frame->ego.orientation));
      headings_off_axis += c < 0.7;  // more than 45 degrees from east or west
    }
  });
  std::printf("%zu first cycles framed, %zu of them heading more than 45 degrees off east-west\n", framed, headings_off_axis);
  EXPECT_GT(framed, 250u);
  EXPECT_GT(headings_off_axis, 20u);  // the case the old framing lost
}

TEST(Render, TheOverviewShowsTheWholeNetworkAndRunWithItsEnd) {
  const auto s = ff::planner::read_commonroad(ff::test::kScenario);
  const auto& problem = s.planning_problems.front();
  const auto r = ff::planner::simulate(s, problem, ff::planner::PlannerConfig::defaults());
  ASSERT_EQ(r.status, ff::planner::AgentStatus::goal_reached);
  const ff::viz::RenderOptions o;
  const auto f = ff::viz::scene_overview(s, problem, r, {}, o);
  EXPECT_EQ(f.driven.size(), r.ego.size());
  EXPECT_FALSE(f.end_bad);
  EXPECT_NE(f.end_label.find("goal_reached"), std::string::npos);
  const auto view = ff::viz::view_window(f, o);
  for (const auto& l : s.lanelets)
    for (const auto& p : l.left) EXPECT_TRUE(view.contains(p)) << "lanelet " << l.id;
  for (const auto& p : f.driven) EXPECT_TRUE(view.contains(p));
  const auto img = ff::viz::render(f, o);
  const auto end = view.to_pixel(f.driven.back());
  const std::uint32_t marker = rgb(img.pixels[static_cast<std::size_t>(std::lround(end.y)) * o.width + std::lround(end.x)]);
  EXPECT_GT((marker >> 8) & 0xff, 140u) << std::hex << marker;  // green: the goal was reached
  EXPECT_LT((marker >> 16) & 0xff, 60u) << std::hex << marker;
}

}  // namespace
