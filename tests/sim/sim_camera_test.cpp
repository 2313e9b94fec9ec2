// SimCamera as a hal::Camera: frames and ground truth, pacing, faults, no allocation on
// capture, and a whole sensor run reproducible from its seed.

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "hal/sim/random_world.hpp"
#include "hal/sim/sim_camera.hpp"
#include "hal/sim/sim_imu.hpp"
#include "hal/sim/sim_motor_controller.hpp"
#include "hal/sim/sim_range_sensor_array.hpp"
#include "hal/sim/sim_world.hpp"
#include "tests/sim/sim_test_support.hpp"
#include "tests/support/alloc_guard.hpp"

namespace ge::hal::sim {
namespace {

constexpr core::Nanos kPeriod = core::kNanosPerSecond / 30;

std::uint64_t fnv(const std::uint8_t* p, std::size_t n, std::uint64_t h = 0xCBF29CE484222325ull) {
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001B3ull;
  return h;
}

TEST(SimCamera, DeliversYuyvStampedOnTheClockWithItsGroundTruth) {
  World w = test::quiet_world();
  w.obstacles.push_back(test::box_at(1500, 0, 300, 300, 300));
  core::ManualClock clock(5000);
  SimWorld world(w, {}, clock);
  SimCamera cam(world, test::small_camera(), kPeriod);
  ASSERT_TRUE(cam.start().ok());
  std::vector<std::uint8_t> buf(cam.format().frame_bytes());
  const core::Result<FrameInfo> f = cam.capture(buf, 0);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->stamp_ns, 5000);
  EXPECT_EQ(f->bytes_used, 160u * 120u * 2u);
  const GroundTruth* t = cam.truth(f->sequence);
  ASSERT_NE(t, nullptr);
  EXPECT_GT(t->stats.floor_pixels, 0u);
  EXPECT_GT(t->stats.obstacle_pixels, 0u);
}

TEST(SimCamera, IsPacedByTheClock) {
  World w = test::quiet_world();
  core::ManualClock clock;
  SimWorld world(w, {}, clock);
  SimCamera cam(world, test::small_camera(), kPeriod);
  ASSERT_TRUE(cam.start().ok());
  std::vector<std::uint8_t> buf(cam.format().frame_bytes());
  ASSERT_TRUE(cam.capture(buf, 0).ok());
  EXPECT_EQ(cam.capture(buf, 0).error().code, core::ErrorCode::kWouldBlock);
  world.step(kPeriod);
  EXPECT_TRUE(cam.capture(buf, 0).ok());
}

TEST(SimCamera, AnInjectedDropLeavesASequenceGap) {
  World w = test::quiet_world();
  core::ManualClock clock;
  SimWorld world(w, {}, clock);
  SimCamera cam(world, test::small_camera(), 0);
  ASSERT_TRUE(cam.start().ok());
  std::vector<std::uint8_t> buf(cam.format().frame_bytes());
  ASSERT_TRUE(cam.faults().drop(1, 1).ok());
  const std::uint32_t first = cam.capture(buf, 0)->sequence;
  EXPECT_EQ(cam.capture(buf, 0).error().code, core::ErrorCode::kWouldBlock);
  EXPECT_EQ(cam.capture(buf, 0)->sequence, first + 2);
}

TEST(SimCamera, CaptureAndTheSensorsAllocateNothingOverManyFrames) {
  const BaseModel base;
  World w = random_world(3, 1, base);
  w.camera.motion_blur = true;
  w.lighting.auto_exposure = true;
  core::ManualClock clock;
  SimWorld world(w, base, clock);
  SimCamera cam(world, test::small_camera(), kPeriod);
  SimRangeSensorArray sonar(world, {RangerModel{}, RangerModel{}});
  SimImu imu(world);
  SimMotorController motors(world);
  ASSERT_TRUE(cam.start().ok());
  ASSERT_TRUE(motors.enable().ok());
  std::vector<std::uint8_t> buf(cam.format().frame_bytes());
  std::vector<RangeReading> ranges(2);
  test::expect_no_allocations(
      [&] {
        for (int i = 0; i < 150; ++i) {
          (void)motors.set_velocity({i % 2 == 0 ? 200 : -100, 200});
          world.step(kPeriod);
          (void)cam.capture(buf, 0);
          (void)sonar.read(ranges);
          (void)imu.read();
          (void)motors.state();
        }
      },
      "150 frames of SimCamera::capture, sonar, IMU and motors");
}

// Everything a lockstep run produces, hashed.
std::uint64_t run_digest(std::uint64_t seed) {
  const BaseModel base;
  World w = random_world(seed, 0, base);
  core::ManualClock clock;
  SimWorld world(w, base, clock);
  SimCamera cam(world, test::small_camera(), kPeriod);
  SimRangeSensorArray sonar(world, {RangerModel{}});
  SimImu imu(world);
  SimMotorController motors(world);
  EXPECT_TRUE(cam.start().ok());
  EXPECT_TRUE(motors.enable().ok());
  std::vector<std::uint8_t> buf(cam.format().frame_bytes());
  std::vector<RangeReading> ranges(1);
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (int i = 0; i < 12; ++i) {
    double l = 0, r = 0;
    path_command(w.path, world.time_s(), l, r);
    EXPECT_TRUE(
        motors.set_velocity({static_cast<std::int32_t>(l), static_cast<std::int32_t>(r)}).ok());
    world.step(kPeriod);
    const core::Result<FrameInfo> f = cam.capture(buf, 0);
    EXPECT_TRUE(f.ok());
    h = fnv(buf.data(), buf.size(), h);
    const GroundTruth* t = cam.truth(f->sequence);
    h = fnv(t->labels.data(), t->labels.size(), h);
    h = fnv(reinterpret_cast<const std::uint8_t*>(t->depth_mm.data()), t->depth_mm.size() * 2, h);
    EXPECT_TRUE(sonar.read(ranges).ok());
    h = fnv(reinterpret_cast<const std::uint8_t*>(&ranges[0].range_mm), 4, h);
    const ImuSample s = imu.read().value();
    h = fnv(reinterpret_cast<const std::uint8_t*>(s.gyro_mrad_s.data()), 12, h);
  }
  const BaseState& b = world.base();
  h = fnv(reinterpret_cast<const std::uint8_t*>(&b.x_mm), sizeof b.x_mm, h);
  return h;
}

TEST(SimDeterminism, TwoRunsWithOneSeedGiveIdenticalFramesAndSensors) {
  EXPECT_EQ(run_digest(21), run_digest(21));
  EXPECT_NE(run_digest(21), run_digest(22));
}

}  // namespace
}  // namespace ge::hal::sim
