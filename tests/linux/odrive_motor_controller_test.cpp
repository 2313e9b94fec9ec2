// OdriveMotorController against SimOdrive on the other end of a CAN socketpair: the real
// driver and the real SocketCAN code, a simulated device that runs on its own thread.

#include "hal/linux/odrive_motor_controller.hpp"

#include <gtest/gtest.h>
#include <net/if.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <numbers>
#include <thread>

#include "hal/linux/odrive_sim.hpp"
#include "hal/linux/socketcan_bus.hpp"
#include "hal/mock/mock_can_bus.hpp"
#include "tests/linux/can_socketpair.hpp"
#include "tests/linux/device_tests.hpp"

namespace ge::hal::linux_hal {
namespace {

using core::ErrorCode;
namespace od = ge::hal::odrive;

// Polls pred (which itself reads the bus) until it holds or 30 s pass. The simulated ODrive
// is a thread in real time: under ThreadSanitizer or qemu-user on a loaded two-core machine
// a step can take 20x what it takes idle, so the bound is far above any passing run (which
// returns as soon as pred holds) and is reached only when the behaviour is wrong.
bool eventually(const std::function<bool()>& pred) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return pred();
}

OdriveConfig test_config() {
  OdriveConfig c;
  c.node_ids = {0, 1};
  c.wheel_radius_mm = 50.0;
  c.gear_ratio = 2.0;
  c.inverted = {false, true};
  c.max_speed_mm_s = 1000;
  c.max_accel_mm_s2 = 10'000'000;  // no visible ramp unless a test sets one
  c.max_decel_mm_s2 = 10'000'000;
  c.heartbeat_timeout_ns = 100 * core::kNanosPerMilli;
  return c;
}

// For the driver against SimOdrive's thread on the wall clock: a 100 ms heartbeat time-out
// (5 of the sim's 20 ms periods) trips whenever a loaded machine stalls the sim thread that
// long, which made enable, set_velocity and the loss counts fail by chance. 1 s is still
// well inside the tests' waits, so a heartbeat that really stops is still seen; the exact
// 100 ms threshold is checked on the manual clock (HeartbeatAgeIsMeasuredOnTheInjectedClock).
OdriveConfig wall_clock_config() {
  OdriveConfig c = test_config();
  c.heartbeat_timeout_ns = core::kNanosPerSecond;
  c.enable_timeout_ns = 10 * core::kNanosPerSecond;  // enable() returns at the first answer
  return c;
}

class OdriveOverCan : public ::testing::Test {
 protected:
  void start_sim(SimOdriveConfig sc = {}) {
    sc.node_ids = {0, 1};
    sc.heartbeat_period_ns = 20 * core::kNanosPerMilli;
    sim_ = std::make_unique<SimOdrive>(pair_.b, sim_clock_, sc);
    thread_ = std::thread([this] {
      while (!stop_.load(std::memory_order_acquire)) sim_->step(core::kNanosPerMilli);
    });
  }
  void TearDown() override {
    stop_.store(true, std::memory_order_release);
    if (thread_.joinable()) thread_.join();
  }

  test::CanSocketPair pair_;
  core::MonotonicClock sim_clock_;
  std::unique_ptr<SimOdrive> sim_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

TEST_F(OdriveOverCan, EnablePutsBothAxesInClosedLoopVelocityRampMode) {
  start_sim();
  const core::MonotonicClock clock;
  OdriveMotorController ctl(pair_.a, clock, wall_clock_config());
  const core::Status s = ctl.enable();
  ASSERT_TRUE(s.ok()) << s.error().message;
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(sim_->axis(i).state, od::AxisState::kClosedLoopControl);
    EXPECT_EQ(sim_->axis(i).mode.control_mode, od::ControlMode::kVelocity);
    EXPECT_EQ(sim_->axis(i).mode.input_mode, od::InputMode::kVelRamp);
  }
  core::Result<MotorState> st = ctl.state();
  ASSERT_TRUE(st.ok());
  EXPECT_TRUE(st->enabled);
  EXPECT_EQ(st->faults[0], kMotorFaultNone);
}

TEST_F(OdriveOverCan, SetVelocityIsMotorRevPerSecondThroughWheelRadiusAndGearRatio) {
  start_sim();
  const core::MonotonicClock clock;
  OdriveMotorController ctl(pair_.a, clock, wall_clock_config());
  ASSERT_TRUE(ctl.enable().ok());
  // 2 pi * 50 mm = 314.16 mm per wheel turn; gear 2: 2 motor rev/s; right side mirrored.
  const auto mm_s = static_cast<std::int32_t>(std::lround(2 * std::numbers::pi * 50.0));
  // A control loop commands cyclically; the host ramp lets the command through within ms.
  ASSERT_TRUE(eventually([&] {
    return ctl.set_velocity({mm_s, mm_s}).ok() &&
           std::abs(sim_->axis(1).input_vel_rev_s + 2.0F) < 0.005F;
  }));
  EXPECT_NEAR(sim_->axis(0).input_vel_rev_s, 2.0, 0.005);
  EXPECT_NEAR(sim_->axis(1).input_vel_rev_s, -2.0, 0.005);
  // The measured speed comes back from the encoder estimates in mm/s, forward positive.
  EXPECT_TRUE(eventually([&] {
    core::Result<MotorState> st = ctl.state();
    return st.ok() && std::abs(st->velocity_mm_s[0] - mm_s) <= 2 &&
           std::abs(st->velocity_mm_s[1] - mm_s) <= 2 && st->encoder_counts[1] > 0;
  }));
}

TEST_F(OdriveOverCan, TheHostRampsWithAccelAndTheHarderDecel) {
  start_sim();
  core::ManualClock clock;
  OdriveConfig c = wall_clock_config();  // enable() waits on the socket in real time
  c.max_accel_mm_s2 = 1000;
  c.max_decel_mm_s2 = 2000;
  c.heartbeat_timeout_ns = core::kNanosPerSecond * 3600;  // the manual clock decides
  OdriveMotorController ctl(pair_.a, clock, c);
  ASSERT_TRUE(ctl.enable().ok());
  const double rev_per_mm = 2.0 / (2 * std::numbers::pi * 50.0);
  clock.advance(100 * core::kNanosPerMilli);
  ASSERT_TRUE(ctl.set_velocity({500, 500}).ok());  // +100 mm/s allowed in 100 ms
  ASSERT_TRUE(eventually([&] { return sim_->axis(0).input_vel_count >= 2; }));
  EXPECT_NEAR(sim_->axis(0).input_vel_rev_s, 100 * rev_per_mm, 1e-4);
  clock.advance(10 * core::kNanosPerMilli);
  ASSERT_TRUE(ctl.set_velocity({0, 0}).ok());  // -20 mm/s allowed in 10 ms
  ASSERT_TRUE(eventually([&] { return sim_->axis(0).input_vel_count >= 3; }));
  EXPECT_NEAR(sim_->axis(0).input_vel_rev_s, 80 * rev_per_mm, 1e-4);
}

TEST_F(OdriveOverCan, LostHeartbeatIsCommLostStopsBothSidesAndClearsWhenItReturns) {
  start_sim();
  const core::MonotonicClock clock;
  OdriveMotorController ctl(pair_.a, clock, wall_clock_config());
  ASSERT_TRUE(ctl.enable().ok());
  ASSERT_TRUE(eventually([&] {
    return ctl.set_velocity({300, 300}).ok() && sim_->axis(1).input_vel_rev_s < -1.0F;
  }));

  sim_->set_silent(0, true);
  ASSERT_TRUE(eventually([&] {
    core::Result<MotorState> st = ctl.state();
    return st.ok() && (st->faults[0] & kMotorFaultCommLost) != 0;
  }));
  EXPECT_EQ(ctl.counters().heartbeat_losses, 1u);
  const core::Status s = ctl.set_velocity({300, 300});
  EXPECT_EQ(s.error().code, ErrorCode::kTimeout);
  EXPECT_NE(std::strstr(s.error().message, "node 0 heartbeat lost"), nullptr) << s.error().message;
  // The side that still answers was told to stop.
  EXPECT_TRUE(eventually([&] { return sim_->axis(1).input_vel_rev_s == 0.0F; }));

  sim_->set_silent(0, false);
  ASSERT_TRUE(eventually([&] {
    core::Result<MotorState> st = ctl.state();
    return st.ok() && st->faults[0] == kMotorFaultNone;
  }));
  EXPECT_TRUE(ctl.set_velocity({100, 100}).ok());
}

TEST_F(OdriveOverCan, AnAxisErrorIsADeviceFaultUntilClearedAndReEnabled) {
  start_sim();
  const core::MonotonicClock clock;
  OdriveMotorController ctl(pair_.a, clock, wall_clock_config());
  ASSERT_TRUE(ctl.enable().ok());
  ASSERT_TRUE(ctl.set_velocity({200, 200}).ok());
  sim_->inject_error(1, od::kErrDcBusUnderVoltage);
  ASSERT_TRUE(eventually([&] {
    core::Result<MotorState> st = ctl.state();
    return st.ok() && (st->faults[1] & kMotorFaultUnderVoltage) != 0;
  }));
  const core::Status s = ctl.set_velocity({200, 200});
  EXPECT_EQ(s.error().code, ErrorCode::kDeviceFault);
  EXPECT_NE(std::strstr(s.error().message, "node 1 in error"), nullptr) << s.error().message;
  EXPECT_TRUE(eventually([&] { return sim_->axis(0).input_vel_rev_s == 0.0F; }));
  EXPECT_EQ(ctl.enable().error().code, ErrorCode::kDeviceFault);  // refused while in error

  ASSERT_TRUE(ctl.clear_faults().ok());
  EXPECT_TRUE(eventually([&] { return sim_->axis(1).active_errors == 0; }));
  const core::Status e = ctl.enable();
  ASSERT_TRUE(e.ok()) << e.error().message;
  EXPECT_TRUE(ctl.set_velocity({200, 200}).ok());
}

TEST_F(OdriveOverCan, TheOdriveWatchdogDisarmsAnAxisThatIsNotCommanded) {
  SimOdriveConfig sc;
  // Longer than a loaded machine can stall the sim thread between the state change and
  // the heartbeat that tells enable() of it (50 ms tripped before enable() returned).
  sc.watchdog_timeout_ns = core::kNanosPerSecond;
  start_sim(sc);
  const core::MonotonicClock clock;
  OdriveMotorController ctl(pair_.a, clock, wall_clock_config());
  ASSERT_TRUE(ctl.enable().ok());
  ASSERT_TRUE(eventually([&] {
    core::Result<MotorState> st = ctl.state();
    return st.ok() && (st->raw_fault[0] & od::kErrWatchdogTimerExpired) != 0 &&
           (st->faults[0] & kMotorFaultCommLost) != 0 && !st->enabled;
  }));
  EXPECT_EQ(ctl.set_velocity({100, 100}).error().code, ErrorCode::kDeviceFault);
}

TEST_F(OdriveOverCan, EstopStopsBothAxesAndLatchesUntilEnable) {
  start_sim();
  const core::MonotonicClock clock;
  OdriveMotorController ctl(pair_.a, clock, wall_clock_config());
  ASSERT_TRUE(ctl.enable().ok());
  ASSERT_TRUE(ctl.estop().ok());
  ASSERT_TRUE(eventually([&] {
    return sim_->axis(0).estop_count == 1 && sim_->axis(1).estop_count == 1 &&
           sim_->axis(1).state == od::AxisState::kIdle;
  }));
  EXPECT_EQ(ctl.set_velocity({100, 100}).error().code, ErrorCode::kStopped);
  core::Result<MotorState> st = ctl.state();
  ASSERT_TRUE(st.ok());
  EXPECT_NE(st->faults[0] & kMotorFaultEstop, 0u);
  ASSERT_TRUE(ctl.clear_faults().ok());
  ASSERT_TRUE(eventually([&] { return sim_->axis(1).active_errors == 0; }));
  ASSERT_TRUE(ctl.enable().ok());
  EXPECT_TRUE(ctl.set_velocity({100, 100}).ok());
}

TEST_F(OdriveOverCan, EnableTimesOutAndNamesTheNodeWhenNoOdriveAnswers) {
  const core::MonotonicClock clock;
  OdriveConfig c = test_config();
  c.enable_timeout_ns = 50 * core::kNanosPerMilli;
  OdriveMotorController ctl(pair_.a, clock, c);
  const core::Status s = ctl.enable();
  EXPECT_EQ(s.error().code, ErrorCode::kTimeout);
  EXPECT_NE(std::strstr(s.error().message, "node 0"), nullptr) << s.error().message;
  EXPECT_EQ(ctl.set_velocity({100, 100}).error().code, ErrorCode::kStopped);
}

TEST(OdriveMotorController, BusOffRefusesToEnableWithAClearError) {
  const core::ManualClock clock;
  mock::MockCanBus bus(clock);
  bus.set_state(CanBusState::kBusOff);
  OdriveMotorController ctl(bus, clock, test_config());
  const core::Status s = ctl.enable();
  EXPECT_EQ(s.error().code, ErrorCode::kDisconnected);
  EXPECT_NE(std::strstr(s.error().message, "bus-off"), nullptr);
}

TEST(OdriveMotorController, HeartbeatAgeIsMeasuredOnTheInjectedClock) {
  core::ManualClock clock;
  mock::MockCanBus bus(clock);
  OdriveMotorController ctl(bus, clock, test_config());
  ASSERT_TRUE(bus.inject(od::encode_heartbeat(0, {0, od::AxisState::kIdle, 0, false})).ok());
  ASSERT_TRUE(bus.inject(od::encode_heartbeat(1, {0, od::AxisState::kIdle, 0, false})).ok());
  ctl.service();  // heartbeats are aged from when the driver reads them
  clock.advance(90 * core::kNanosPerMilli);
  EXPECT_EQ(ctl.state()->faults[0] & kMotorFaultCommLost, 0u);
  clock.advance(20 * core::kNanosPerMilli);  // 110 ms since the heartbeat: lost
  core::Result<MotorState> st = ctl.state();
  EXPECT_NE(st->faults[0] & kMotorFaultCommLost, 0u);
  EXPECT_NE(st->faults[1] & kMotorFaultCommLost, 0u);
  EXPECT_EQ(ctl.counters().heartbeat_losses, 2u);
  EXPECT_EQ(ctl.counters().stops_commanded, 1u);
}

// The same driver and simulated ODrive over a real vcan0 (the kernel tier's VM has one):
// CAN_RAW sockets, kernel filters and timestamps instead of a socketpair.
TEST(OdriveOverVcan, EnablesDrivesAndReportsALostHeartbeatOverARealCanInterface) {
  if (!test::kOwnDevices) GTEST_SKIP() << test::kSharedDeviceSkip;
  if (::if_nametoindex("vcan0") == 0) GTEST_SKIP() << "no vcan0 here (the kernel tier has one)";
  core::Result<SocketCanBus> host_bus = SocketCanBus::open("vcan0");
  core::Result<SocketCanBus> sim_bus = SocketCanBus::open("vcan0");
  ASSERT_TRUE(host_bus.ok()) << host_bus.error().message;
  ASSERT_TRUE(sim_bus.ok()) << sim_bus.error().message;
  const core::MonotonicClock clock;
  SimOdriveConfig sc;
  sc.node_ids = {0, 1};
  sc.heartbeat_period_ns = 20 * core::kNanosPerMilli;
  SimOdrive sim(*sim_bus, clock, sc);
  std::atomic<bool> stop{false};
  std::thread sim_thread([&] {
    while (!stop.load(std::memory_order_acquire)) sim.step(core::kNanosPerMilli);
  });
  struct Joiner {
    std::atomic<bool>& stop;
    std::thread& t;
    ~Joiner() {
      stop.store(true, std::memory_order_release);
      t.join();
    }
  } joiner{stop, sim_thread};

  OdriveMotorController ctl(*host_bus, clock, wall_clock_config());
  const core::Status s = ctl.enable();
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(sim.axis(0).state, od::AxisState::kClosedLoopControl);
  const auto mm_s = static_cast<std::int32_t>(std::lround(2 * std::numbers::pi * 50.0));
  ASSERT_TRUE(eventually([&] {
    return ctl.set_velocity({mm_s, mm_s}).ok() &&
           std::abs(sim.axis(1).input_vel_rev_s + 2.0F) < 0.005F;
  }));
  EXPECT_NEAR(sim.axis(0).input_vel_rev_s, 2.0, 0.005);
  EXPECT_TRUE(host_bus->kernel_timestamps());

  sim.set_silent(1, true);
  ASSERT_TRUE(eventually([&] {
    core::Result<MotorState> st = ctl.state();
    return st.ok() && (st->faults[1] & kMotorFaultCommLost) != 0;
  }));
  EXPECT_TRUE(eventually([&] { return sim.axis(0).input_vel_rev_s == 0.0F; }));
  sim.set_silent(1, false);
  EXPECT_TRUE(eventually([&] {
    core::Result<MotorState> st = ctl.state();
    return st.ok() && st->faults[1] == kMotorFaultNone;
  }));
}

}  // namespace
}  // namespace ge::hal::linux_hal
