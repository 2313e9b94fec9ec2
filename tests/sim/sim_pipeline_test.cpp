// The perception pipeline on the simulated drivers, stepped in lockstep
// (PerceptionPipeline::step_once): every shipped scenario runs, and a run is reproducible
// to the byte from its seed.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "hal/sim/sim_camera.hpp"
#include "hal/sim/sim_world.hpp"
#include "hal/sim/world_file.hpp"
#include "host/app/drivers.hpp"
#include "host/app/perception_pipeline.hpp"
#include "host/app/robot_config.hpp"

namespace ge::app {
namespace {

namespace sim = hal::sim;

RobotConfig sim_robot() {
  RobotConfig c = default_robot_config();
  c.camera.driver = c.rangers.driver = c.imu.driver = c.motors.driver = "sim";
  return c;
}

struct RunOutput {
  std::uint64_t digest = 0xCBF29CE484222325ull;
  std::uint64_t frames = 0;
  std::uint64_t truth_frames = 0;
};

void mix(RunOutput& o, const std::uint8_t* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) o.digest = (o.digest ^ p[i]) * 0x100000001B3ull;
}

RunOutput run(const sim::World& world, int frames) {
  const RobotConfig config = sim_robot();
  core::ManualClock clock;
  const core::MonotonicClock timing;
  sim::SimWorld sim_world(world, sim_base_model(config), clock);
  Drivers d = make_drivers(config, clock, {.pace_camera = true, .sim_world = &sim_world});
  auto* camera = dynamic_cast<sim::SimCamera*>(d.camera.get());
  EXPECT_NE(camera, nullptr);
  EXPECT_TRUE(d.camera->start().ok());
  EXPECT_TRUE(d.motors->enable().ok());
  PerceptionPipeline pipeline(config, *d.camera, clock, timing, {});
  std::vector<hal::RangeReading> ranges(d.rangers->count());
  RunOutput out;
  for (int i = 0; i < frames; ++i) {
    double l = 0, r = 0;
    sim::path_command(world.path.empty() ? sim::default_path(300) : world.path, sim_world.time_s(),
                      l, r);
    (void)d.motors->set_velocity({static_cast<std::int32_t>(l), static_cast<std::int32_t>(r)});
    sim_world.step(core::kNanosPerSecond / config.camera.fps);
    EXPECT_TRUE(d.rangers->read(ranges).ok());
    for (const hal::RangeReading& rr : ranges)
      mix(out, reinterpret_cast<const std::uint8_t*>(&rr.range_mm), 4);
    if (!pipeline.step_once()) continue;
    const pipeline::FrameRecord* f = pipeline.last_frame();
    ++out.frames;
    mix(out, f->raw.data(), f->raw.size());
    const vision::ConstPlaneView y = f->plane(pipeline::FrameRecord::Plane::kY);
    mix(out, y.data, static_cast<std::size_t>(y.stride) * static_cast<std::size_t>(y.height));
    if (const sim::GroundTruth* t = camera->truth(f->info.sequence); t != nullptr) {
      ++out.truth_frames;
      mix(out, t->labels.data(), t->labels.size());
    }
  }
  return out;
}

TEST(SimPipeline, EveryFrameReachesTheSinkInLockstepWithItsGroundTruth) {
  const RunOutput o = run(sim::default_world(sim_base_model(sim_robot())), 6);
  EXPECT_EQ(o.frames, 6u);
  EXPECT_EQ(o.truth_frames, 6u);
}

TEST(SimPipeline, TwoRunsWithOneSeedAreIdenticalToTheByte) {
  const sim::World w = sim::default_world(sim_base_model(sim_robot()));
  const RunOutput a = run(w, 8), b = run(w, 8);
  EXPECT_EQ(a.digest, b.digest);
  sim::World other = w;
  other.seed = 99;
  EXPECT_NE(run(other, 8).digest, a.digest);
}

TEST(SimPipeline, TheSimDriversNeedAWorld) {
  EXPECT_THROW((void)make_drivers(sim_robot(), core::MonotonicClock{}, {}), ConfigError);
}

class Scenario : public ::testing::TestWithParam<std::string> {};

TEST_P(Scenario, LoadsAndRunsAFewFrames) {
  const RobotConfig config = sim_robot();
  const sim::World w = sim::load_world_file(std::string(GE_SIM_WORLDS_DIR) + "/" + GetParam(),
                                            sim_base_model(config));
  const RunOutput o = run(w, 4);
  EXPECT_EQ(o.frames, 4u);
}

std::vector<std::string> scenarios() {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(GE_SIM_WORLDS_DIR)) {
    if (e.path().extension() == ".yaml") names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

INSTANTIATE_TEST_SUITE_P(Worlds, Scenario, ::testing::ValuesIn(scenarios()),
                         [](const auto& param_info) {
                           std::string n = param_info.param.substr(0, param_info.param.size() - 5);
                           for (char& c : n) {
                             if (c == '-') c = '_';
                           }
                           return n;
                         });

}  // namespace
}  // namespace ge::app
