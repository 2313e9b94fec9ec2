// The composition root's MCU drivers (host/app/drivers.cpp): motors.driver mcu_serial with
// rangers/imu mcu, given a simulated world, build the virtual MCU in lockstep with it; the
// robot file host/app/robots/mcu-sim.yaml drives through it as `groundeye sim` does.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "hal/sim/sim_range_sensor_array.hpp"
#include "hal/sim/sim_world.hpp"
#include "host/app/drivers.hpp"

namespace ge::app {
namespace {

std::string read_file(const char* path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

RobotConfig mcu_sim_robot() {
  const std::string yaml = read_file(GE_MCU_SIM_ROBOT);
  EXPECT_FALSE(yaml.empty()) << GE_MCU_SIM_ROBOT;
  return load_robot_config_string(yaml, GE_MCU_SIM_ROBOT);
}

// A wall 2.5 m ahead of the start, across the room.
hal::sim::World wall_world() {
  hal::sim::World w;
  hal::sim::Obstacle wall;
  wall.x_mm = 2600;
  wall.length_mm = 200;
  wall.width_mm = 5000;
  wall.height_mm = 1000;
  w.obstacles.push_back(wall);
  return w;
}

TEST(McuDriversTest, TheMcuSimRobotDrivesInTheWorldThroughTheVirtualMcu) {
  const RobotConfig c = mcu_sim_robot();
  ASSERT_EQ(c.motors.driver, "mcu_serial");
  core::ManualClock clock{0};
  const hal::sim::World def = wall_world();
  hal::sim::SimWorld world(def, sim_base_model(c), clock);
  Drivers d = make_drivers(c, clock, {.pace_camera = true, .sim_world = &world});
  ASSERT_NE(d.rangers, nullptr);
  ASSERT_NE(d.imu, nullptr);
  ASSERT_NE(d.motors, nullptr);
  ASSERT_EQ(d.rangers->count(), 4u);
  ASSERT_TRUE(d.motors->enable().ok());
  // groundeye sim's loop: one command per 33 ms camera period, then the world steps.
  std::vector<hal::RangeReading> r(4);
  for (int i = 0; i < 60; ++i) {
    ASSERT_TRUE(d.motors->set_velocity({250, 250}).ok()) << "frame " << i;
    world.step(33 * core::kNanosPerMilli);
  }
  EXPECT_NEAR(world.base().track_mm_s[0], 250.0, 15.0);
  EXPECT_GT(world.base().x_mm, 250.0 * 1.98 - 150.0);  // 1.98 s, less the speed-up
  ASSERT_TRUE(d.rangers->read(r).ok());
  const hal::sim::SimRangeSensorArray truth(world,
                                            {{180, 60, c.camera.mount.height_mm, 0, 15, 20, 4000}});
  EXPECT_EQ(r[0].status, hal::RangeStatus::kValid);
  // Up to one 60 ms cycle (plus the echo) old at 250 mm/s, and 3 mm of HC-SR04 resolution.
  EXPECT_NEAR(static_cast<double>(r[0].range_mm), truth.true_range_mm(0), 3.0 + 250 * 0.08);
  EXPECT_EQ(r[2].status, hal::RangeStatus::kNoEcho);  // the left one: an empty room
  auto imu = d.imu->read();
  ASSERT_TRUE(imu.ok());
  EXPECT_NEAR(imu->accel_mm_s2[2], 9807, 60);
  // The drivers release the world when they go.
  d = Drivers{};
  EXPECT_EQ(world.substep_observer(), nullptr);
}

TEST(McuDriversTest, RangersOnTheMcuWithoutTheMcuLinkAreRefusedWithTheFix) {
  RobotConfig c = mcu_sim_robot();
  c.motors.driver = "sim";
  core::ManualClock clock{0};
  const hal::sim::World def = wall_world();
  hal::sim::SimWorld world(def, sim_base_model(c), clock);
  try {
    (void)make_drivers(c, clock, {.sim_world = &world});
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("set motors.driver to mcu_serial"), std::string::npos)
        << e.what();
  }
}

TEST(McuDriversTest, MoreRangersThanTheNodeTimesAreRefusedNamingTheFile) {
  RobotConfig c = mcu_sim_robot();
  while (c.rangers.sensors.size() < 7) {
    RangerConfig extra = c.rangers.sensors.back();
    extra.name += "x";
    c.rangers.sensors.push_back(extra);
  }
  core::ManualClock clock{0};
  const hal::sim::World def = wall_world();
  hal::sim::SimWorld world(def, sim_base_model(c), clock);
  try {
    (void)make_drivers(c, clock, {.sim_world = &world});
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("mcu-sim.yaml"), std::string::npos) << m;
    EXPECT_NE(m.find("at most 6"), std::string::npos) << m;
  }
  EXPECT_EQ(world.substep_observer(), nullptr);
}

}  // namespace
}  // namespace ge::app
