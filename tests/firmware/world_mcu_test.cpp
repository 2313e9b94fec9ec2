// The virtual MCU driven by the simulated world (firmware/virtual/world_mcu.hpp): the
// unchanged firmware/core Node in lockstep with hal/sim's SimWorld, the host's McuLink over
// an in-process byte pipe. Everything is stepped by the world's ManualClock: deterministic.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "firmware/virtual/world_mcu.hpp"
#include "tests/support/alloc_guard.hpp"

namespace ge::firmware::sim {
namespace {

using hal::sim::RangerModel;

// A wall across the robot's path, 3 m ahead (face at x = 2900 mm).
hal::sim::World wall_world() {
  hal::sim::World w;
  w.name = "wall-ahead";
  w.base.encoder_noise = 0.0;  // encoders true to the track: the MCU's loops hold true speed
  hal::sim::Obstacle wall;
  wall.kind = hal::sim::ObstacleKind::kBox;
  wall.x_mm = 3000;
  wall.length_mm = 200;
  wall.width_mm = 4000;
  wall.height_mm = 1000;
  w.obstacles.push_back(wall);
  return w;
}

// A forward ranger at the bow, one looking left into the empty room.
std::vector<RangerModel> rangers() {
  return {RangerModel{180, 0, 300, 0, 15, 20, 4500}, RangerModel{0, 150, 300, 90, 15, 20, 4500}};
}

class WorldMcuTest : public ::testing::Test {
 protected:
  WorldMcuTest() : world_(world_def_, hal::sim::BaseModel{}, clock_) {}

  void run_ms(int ms) { world_.step(ms * core::kNanosPerMilli); }
  // The host's loop at 50 Hz: a velocity command every 20 ms (as groundeye sim's frame loop).
  void drive_ms(std::int32_t left, std::int32_t right, int ms) {
    for (int t = 0; t < ms; t += 20) {
      ASSERT_TRUE(mcu_->link().motors().set_velocity({left, right}).ok()) << "at " << t << " ms";
      run_ms(20);
    }
  }
  void enable() { ASSERT_TRUE(mcu_->link().motors().enable().ok()); }

  hal::sim::World world_def_ = wall_world();
  core::ManualClock clock_{0};
  hal::sim::SimWorld world_;
  std::unique_ptr<WorldMcu> mcu_ = std::make_unique<WorldMcu>(world_, WorldMcuConfig{rangers()});
};

TEST_F(WorldMcuTest, ConnectsAtOnceAndAttachesToTheWorld) {
  EXPECT_TRUE(mcu_->link().connected());
  EXPECT_EQ(world_.substep_observer(), mcu_.get());
  EXPECT_EQ(mcu_->link().ranges().count(), 2u);
  mcu_.reset();
  EXPECT_EQ(world_.substep_observer(), nullptr);
}

TEST_F(WorldMcuTest, DrivesForwardAndTheWorldMovesAsCommanded) {
  enable();
  drive_ms(300, 300, 1000);  // speed up (world: 1000 mm/s^2) and settle
  const double x0 = world_.base().x_mm;
  drive_ms(300, 300, 1000);
  const hal::sim::BaseState& b = world_.base();
  // The MCU's PI loops hold the commanded track speed in the world: within 15 mm/s
  // (the loop's 8 ms encoder window quantises speed to 1.2 mm/s at 0.1 mm per count).
  EXPECT_NEAR(b.track_mm_s[0], 300.0, 15.0);
  EXPECT_NEAR(b.track_mm_s[1], 300.0, 15.0);
  EXPECT_NEAR(b.x_mm - x0, 300.0, 15.0);  // 1 s at 300 mm/s
  EXPECT_NEAR(b.y_mm, 0.0, 5.0);
  EXPECT_NEAR(b.yaw_rad, 0.0, 0.01);
  // The host reads the same through the MCU's MotorState.
  auto st = mcu_->link().motors().state();
  ASSERT_TRUE(st.ok());
  EXPECT_TRUE(st->enabled);
  EXPECT_NEAR(st->velocity_mm_s[0], 300, 15);
  EXPECT_NEAR(st->velocity_mm_s[1], 300, 15);
  // Encoder counts the node accumulated are the world's (x4 counts, 0.1 mm each).
  EXPECT_NEAR(static_cast<double>(st->encoder_counts[0]), static_cast<double>(b.encoder_counts[0]),
              40.0);  // up to 20 ms old
}

TEST_F(WorldMcuTest, TurnsOnTheSpotWithTheGyroSeeingTheYawRate) {
  enable();
  drive_ms(-200, 200, 1500);
  const hal::sim::BaseState& b = world_.base();
  EXPECT_NEAR(b.forward_mm_s, 0.0, 10.0);
  EXPECT_NEAR(b.yaw_rate_rad_s, 400.0 / 300.0, 0.08);  // (vr - vl) / track width
  auto imu = mcu_->link().imu().read();
  ASSERT_TRUE(imu.ok());
  EXPECT_NEAR(imu->gyro_mrad_s[2], b.yaw_rate_rad_s * 1000.0, 80.0);
  EXPECT_NEAR(imu->accel_mm_s2[2], 9807, 60);
}

TEST_F(WorldMcuTest, RangesReportedByTheMcuMatchTheWorldsWithinHcSr04Resolution) {
  // The world's own sonar geometry, noise-free, for the truth.
  const hal::sim::SimRangeSensorArray truth(world_, rangers());
  run_ms(200);  // a few 60 ms ranger cycles
  std::array<hal::RangeReading, 2> r{};
  ASSERT_TRUE(mcu_->link().ranges().read(r).ok());
  EXPECT_EQ(r[0].status, hal::RangeStatus::kValid);
  EXPECT_NEAR(truth.true_range_mm(0), 2720.0, 1.0);
  EXPECT_NEAR(static_cast<double>(r[0].range_mm), truth.true_range_mm(0), 3.0);  // 3 mm: HC-SR04
  EXPECT_EQ(r[1].status, hal::RangeStatus::kNoEcho);  // nothing to the left
  // Driving toward the wall, every report follows the world's range at its trigger time.
  enable();
  for (int i = 0; i < 40; ++i) {
    drive_ms(400, 400, 60);
    ASSERT_TRUE(mcu_->link().ranges().read(r).ok());
    ASSERT_EQ(r[0].status, hal::RangeStatus::kValid);
    // Host and node clocks share their origin here, so the reading's stamp is the trigger's.
    const auto trigger_us = static_cast<std::uint32_t>(r[0].stamp_ns / core::kNanosPerMicro);
    const std::int64_t at_trigger = mcu_->true_range_at_trigger_mm(0, trigger_us);
    ASSERT_GT(at_trigger, 0) << "no trigger at " << trigger_us << " us";
    EXPECT_NEAR(static_cast<double>(r[0].range_mm), static_cast<double>(at_trigger), 3.0);
  }
  EXPECT_LT(truth.true_range_mm(0), 2720.0 - 700.0);  // it did approach
  // A report is up to one 60 ms cycle old (plus its echo time): 400 mm/s * 80 ms.
  EXPECT_NEAR(static_cast<double>(r[0].range_mm), truth.true_range_mm(0), 3.0 + 400 * 0.08);
}

TEST_F(WorldMcuTest, HeartbeatLossMakesTheFailsafeRampTheRobotToAStop) {
  enable();
  drive_ms(400, 400, 1200);
  ASSERT_NEAR(world_.base().track_mm_s[0], 400.0, 20.0);
  // The host hangs: no commands, no service, so no heartbeats.
  mcu_->set_host_services(false);
  const std::uint32_t silent_from_us = mcu_->node_time_us();
  run_ms(80);
  EXPECT_EQ(mcu_->node().failsafe_state(), proto::FailsafeState::kActive);  // not before 100 ms
  std::uint32_t tripped_us = 0;
  for (int i = 0; i < 60 && tripped_us == 0; ++i) {
    run_ms(1);
    if (mcu_->node().failsafe_state() == proto::FailsafeState::kCommLost)
      tripped_us = mcu_->node_time_us();
  }
  ASSERT_NE(tripped_us, 0u);
  // The last heartbeat went out up to 20 ms before the host went silent.
  EXPECT_GE(tripped_us - silent_from_us, 80'000u);
  EXPECT_LE(tripped_us - silent_from_us, 101'000u);
  // A ramp, not a cut: 50 ms later the robot is slower but still moving.
  run_ms(50);
  EXPECT_LT(world_.base().track_mm_s[0], 330.0);
  EXPECT_GT(world_.base().track_mm_s[0], 100.0);
  run_ms(400);
  EXPECT_NEAR(world_.base().track_mm_s[0], 0.0, 2.0);
  EXPECT_NEAR(world_.base().track_mm_s[1], 0.0, 2.0);
  EXPECT_EQ(mcu_->duty_q15(Side::kLeft), 0);
  EXPECT_EQ(mcu_->duty_q15(Side::kRight), 0);
  // The host comes back: the MCU reports the time-out and stays stopped until enable().
  mcu_->set_host_services(true);
  run_ms(40);
  ASSERT_TRUE(mcu_->link().mcu_status().has_value());
  EXPECT_GE(mcu_->link().mcu_status()->heartbeat_timeouts, 1);
  EXPECT_EQ(mcu_->node().failsafe_state(), proto::FailsafeState::kDisarmed);
  EXPECT_EQ(mcu_->link().motors().set_velocity({400, 400}).error().code, core::ErrorCode::kStopped);
  const double x = world_.base().x_mm;
  run_ms(200);
  EXPECT_NEAR(world_.base().x_mm, x, 1.0);
}

TEST_F(WorldMcuTest, EstopCommandCutsTheOutputsOnTheNextTick) {
  enable();
  drive_ms(400, 400, 1000);
  ASSERT_NE(mcu_->duty_q15(Side::kLeft), 0);
  ASSERT_TRUE(mcu_->link().motors().estop().ok());
  run_ms(2);  // 1 ms to the node, its next tick cuts
  EXPECT_EQ(mcu_->duty_q15(Side::kLeft), 0);
  EXPECT_EQ(mcu_->duty_q15(Side::kRight), 0);
  EXPECT_EQ(mcu_->node().failsafe_state(), proto::FailsafeState::kEstop);
  run_ms(300);  // the world brakes at max_decel (2000 mm/s^2): 200 ms from 400 mm/s
  EXPECT_NEAR(world_.base().track_mm_s[0], 0.0, 1.0);
  EXPECT_EQ(mcu_->link().motors().set_velocity({400, 400}).error().code, core::ErrorCode::kStopped);
}

TEST_F(WorldMcuTest, EstopInputStopsAndHoldsUntilReleasedAndCleared) {
  enable();
  drive_ms(400, 400, 1000);
  mcu_->set_estop_input(true);
  run_ms(1);
  EXPECT_EQ(mcu_->duty_q15(Side::kLeft), 0);
  mcu_->set_estop_input(false);
  run_ms(300);
  EXPECT_EQ(mcu_->node().failsafe_state(), proto::FailsafeState::kEstop);  // latched
  EXPECT_NEAR(world_.base().track_mm_s[0], 0.0, 1.0);
  ASSERT_TRUE(mcu_->link().motors().clear_faults().ok());
  enable();
  drive_ms(200, 200, 1000);
  EXPECT_NEAR(world_.base().track_mm_s[0], 200.0, 15.0);
}

TEST_F(WorldMcuTest, DrivingIntoTheWallStallsTheTracksAndTheMcuFaultsTheEncoders) {
  enable();
  drive_ms(500, 500, 7000);  // 2.5 m to the wall at up to 500 mm/s, then pushing
  EXPECT_GE(world_.collision_count(), 1u);
  auto st = mcu_->link().motors().state();
  ASSERT_TRUE(st.ok());
  EXPECT_TRUE(st->faults[0] & hal::kMotorFaultEncoder);
  EXPECT_EQ(mcu_->duty_q15(Side::kLeft), 0);
}

TEST_F(WorldMcuTest, SteadyStateStepsDoNotAllocate) {
  enable();
  drive_ms(300, 300, 500);
  test::expect_no_allocations(
      [&] {
        for (int i = 0; i < 100; ++i) {
          (void)mcu_->link().motors().set_velocity({300, 250});
          run_ms(20);
        }
      },
      "2 s of lockstep world + virtual MCU + McuLink");
}

// One scripted run; returns what a replay must reproduce exactly.
std::vector<double> scripted_run() {
  const hal::sim::World def = wall_world();
  core::ManualClock clock{0};
  hal::sim::SimWorld world(def, hal::sim::BaseModel{}, clock);
  WorldMcu mcu(world, WorldMcuConfig{rangers()});
  std::vector<double> trace;
  EXPECT_TRUE(mcu.link().motors().enable().ok());
  for (int i = 0; i < 100; ++i) {
    (void)mcu.link().motors().set_velocity({i < 60 ? 350 : 100, 300});
    world.step(20 * core::kNanosPerMilli);
    std::array<hal::RangeReading, 2> r{};
    (void)mcu.link().ranges().read(r);
    const hal::sim::BaseState& b = world.base();
    trace.insert(trace.end(), {b.x_mm, b.y_mm, b.yaw_rad, static_cast<double>(b.encoder_counts[0]),
                               static_cast<double>(r[0].range_mm),
                               static_cast<double>(mcu.duty_q15(Side::kRight))});
  }
  return trace;
}

TEST(WorldMcuDeterminismTest, TheSameRunTwiceGivesTheSameResultToTheBit) {
  const std::vector<double> a = scripted_run();
  const std::vector<double> b = scripted_run();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b);
  EXPECT_GT(a[a.size() - 6], 500.0);  // it moved
}

TEST(WorldMcuConfigTest, MoreRangersThanTheNodeTimesIsRefusedAtStartUp) {
  const hal::sim::World def = wall_world();
  core::ManualClock clock{0};
  hal::sim::SimWorld world(def, hal::sim::BaseModel{}, clock);
  WorldMcuConfig c;
  c.rangers.assign(7, RangerModel{});
  EXPECT_THROW(WorldMcu(world, c), std::invalid_argument);
  EXPECT_EQ(world.substep_observer(), nullptr);
}

}  // namespace
}  // namespace ge::firmware::sim
