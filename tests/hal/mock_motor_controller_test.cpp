// MockMotorController: enable / disable / e-stop state machine, recorded commands, a
// velocity and encoder model on the injected clock, and faults on both scripts.
#include "hal/mock/mock_motor_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/alloc_guard.hpp"
namespace ge::hal::mock {
namespace {

using core::ErrorCode;
using core::kNanosPerMilli;
using core::kNanosPerSecond;
using core::ManualClock;

constexpr std::size_t kL = static_cast<std::size_t>(Side::kLeft);
constexpr std::size_t kR = static_cast<std::size_t>(Side::kRight);

class MockMotorControllerTest : public ::testing::Test {
 protected:
  void enable_and_drive(std::int32_t left_mm_s, std::int32_t right_mm_s) {
    ASSERT_TRUE(motors_.enable().ok());
    ASSERT_TRUE(motors_.set_velocity({left_mm_s, right_mm_s}).ok());
  }
  MotorState state() {
    auto s = motors_.state();
    EXPECT_TRUE(s.ok());
    return s.ok() ? *s : MotorState{};
  }

  ManualClock clock_;
  MockMotorController motors_{clock_};
};

// --- state machine ------------------------------------------------------------------------

TEST_F(MockMotorControllerTest, StartsDisabled) {
  EXPECT_FALSE(motors_.enabled());
  EXPECT_FALSE(state().enabled);
}

TEST_F(MockMotorControllerTest, SetVelocityWhileNotEnabledIsStopped) {
  EXPECT_EQ(motors_.set_velocity({100, 100}).error().code, ErrorCode::kStopped);
  EXPECT_EQ(motors_.command_count(), 0u);
}

TEST_F(MockMotorControllerTest, EnabledControllerRecordsTheCommand) {
  enable_and_drive(300, -200);
  EXPECT_EQ(motors_.last_command().left_mm_s, 300);
  EXPECT_EQ(motors_.last_command().right_mm_s, -200);
  EXPECT_EQ(motors_.command_count(), 1u);
}

TEST_F(MockMotorControllerTest, DisableStopsTheMotorsAndRejectsCommands) {
  enable_and_drive(300, 300);
  ASSERT_TRUE(motors_.disable().ok());
  EXPECT_EQ(state().velocity_mm_s[kL], 0);
  EXPECT_EQ(motors_.set_velocity({100, 100}).error().code, ErrorCode::kStopped);
}

TEST_F(MockMotorControllerTest, EstopStopsAtOnceAndRaisesTheEstopBit) {
  enable_and_drive(300, 300);
  ASSERT_TRUE(motors_.estop().ok());
  const MotorState s = state();
  EXPECT_EQ(s.velocity_mm_s[kL], 0);
  EXPECT_EQ(s.velocity_mm_s[kR], 0);
  EXPECT_NE(s.faults[kL] & kMotorFaultEstop, 0u);
  EXPECT_FALSE(s.enabled);
}

TEST_F(MockMotorControllerTest, EstopLatchesUntilEnable) {
  enable_and_drive(300, 300);
  ASSERT_TRUE(motors_.estop().ok());
  EXPECT_EQ(motors_.set_velocity({100, 100}).error().code, ErrorCode::kStopped);
  ASSERT_TRUE(motors_.clear_faults().ok());
  EXPECT_TRUE(motors_.estopped());
  EXPECT_EQ(motors_.set_velocity({100, 100}).error().code, ErrorCode::kStopped);
  ASSERT_TRUE(motors_.enable().ok());
  EXPECT_FALSE(motors_.estopped());
  EXPECT_EQ(state().faults[kL] & kMotorFaultEstop, 0u);
  EXPECT_TRUE(motors_.set_velocity({100, 100}).ok());
}

TEST_F(MockMotorControllerTest, InjectedFaultSetsBitsAndMakesSetVelocityADeviceFault) {
  enable_and_drive(300, 300);
  motors_.inject_fault(Side::kRight, kMotorFaultOverCurrent, 0x31);
  const MotorState s = state();
  EXPECT_EQ(s.faults[kR], static_cast<std::uint32_t>(kMotorFaultOverCurrent));
  EXPECT_EQ(s.raw_fault[kR], 0x31u);
  EXPECT_EQ(s.faults[kL], 0u);
  EXPECT_EQ(motors_.set_velocity({100, 100}).error().code, ErrorCode::kDeviceFault);
}

TEST_F(MockMotorControllerTest, FaultedControllerStopsDriving) {
  enable_and_drive(300, 300);
  motors_.inject_fault(Side::kLeft, kMotorFaultOverTemperature);
  EXPECT_EQ(state().velocity_mm_s[kL], 0);
  EXPECT_EQ(state().velocity_mm_s[kR], 0);
}

TEST_F(MockMotorControllerTest, ClearFaultsRestoresCommands) {
  enable_and_drive(300, 300);
  motors_.inject_fault(Side::kLeft, kMotorFaultEncoder);
  ASSERT_TRUE(motors_.clear_faults().ok());
  EXPECT_EQ(state().faults[kL], 0u);
  EXPECT_TRUE(motors_.set_velocity({100, 100}).ok());
}

// --- model --------------------------------------------------------------------------------

TEST_F(MockMotorControllerTest, MeasuredVelocityEqualsTheCommandAtOnceByDefault) {
  enable_and_drive(250, -120);
  const MotorState s = state();
  EXPECT_EQ(s.velocity_mm_s[kL], 250);
  EXPECT_EQ(s.velocity_mm_s[kR], -120);
}

TEST_F(MockMotorControllerTest, EncoderIntegratesVelocityOverTheInjectedClock) {
  enable_and_drive(500, -250);
  clock_.advance(2 * kNanosPerSecond);
  const MotorState s = state();
  EXPECT_EQ(s.encoder_counts[kL], 1000);  // 1000 counts/m: one per mm
  EXPECT_EQ(s.encoder_counts[kR], -500);
}

TEST_F(MockMotorControllerTest, EncoderIsExactWhenPolledOften) {
  enable_and_drive(500, 500);
  for (int i = 0; i < 1000; ++i) {
    clock_.advance(kNanosPerMilli);
    static_cast<void>(motors_.state());
  }
  EXPECT_EQ(state().encoder_counts[kL], 500);
}

TEST_F(MockMotorControllerTest, EncoderHoldsWhileStopped) {
  enable_and_drive(500, 500);
  clock_.advance(kNanosPerSecond);
  ASSERT_TRUE(motors_.disable().ok());
  clock_.advance(kNanosPerSecond);
  EXPECT_EQ(state().encoder_counts[kL], 500);
}

TEST_F(MockMotorControllerTest, StateIsStampedWithTheClock) {
  clock_.advance(7 * kNanosPerMilli);
  EXPECT_EQ(state().stamp_ns, clock_.now_ns());
}

TEST(MockMotorControllerModel, CountsPerMetreScalesTheEncoder) {
  ManualClock clock;
  MockMotorController motors(clock, MockMotorConfig{0, 4096});
  ASSERT_TRUE(motors.enable().ok());
  ASSERT_TRUE(motors.set_velocity({1000, 1000}).ok());
  clock.advance(kNanosPerSecond);
  const auto s = motors.state();
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->encoder_counts[kL], 4096);
}

TEST(MockMotorControllerModel, FirstOrderLagReaches63PercentAfterOneTimeConstant) {
  ManualClock clock;
  MockMotorController motors(clock, MockMotorConfig{100 * kNanosPerMilli, 1000});
  ASSERT_TRUE(motors.enable().ok());
  ASSERT_TRUE(motors.set_velocity({1000, 1000}).ok());
  clock.advance(100 * kNanosPerMilli);
  const auto s = motors.state();
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->velocity_mm_s[kL],
            static_cast<std::int32_t>(std::lround(1000 * (1 - std::exp(-1.0)))));
}

TEST(MockMotorControllerModel, FirstOrderLagDoesNotDependOnPollRate) {
  ManualClock clock_a, clock_b;
  const MockMotorConfig config{50 * kNanosPerMilli, 1000};
  MockMotorController polled(clock_a, config), unpolled(clock_b, config);
  for (auto* m : {&polled, &unpolled}) {
    ASSERT_TRUE(m->enable().ok());
    ASSERT_TRUE(m->set_velocity({800, 800}).ok());
  }
  for (int i = 0; i < 200; ++i) {
    clock_a.advance(kNanosPerMilli);
    static_cast<void>(polled.state());
  }
  clock_b.advance(200 * kNanosPerMilli);
  const auto a = polled.state(), b = unpolled.state();
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->velocity_mm_s[kL], b->velocity_mm_s[kL]);
  EXPECT_EQ(a->encoder_counts[kL], b->encoder_counts[kL]);
}

// --- command faults -----------------------------------------------------------------------

TEST_F(MockMotorControllerTest, DroppedCommandReturnsOkButIsNeverApplied) {
  enable_and_drive(100, 100);
  ASSERT_TRUE(motors_.command_faults().drop().ok());
  EXPECT_TRUE(motors_.set_velocity({400, 400}).ok());
  EXPECT_EQ(motors_.last_command().left_mm_s, 100);
  EXPECT_EQ(motors_.command_count(), 1u);
  EXPECT_EQ(state().velocity_mm_s[kL], 100);
}

TEST_F(MockMotorControllerTest, InjectedCommandErrorIsReturnedForTheNextNCalls) {
  ASSERT_TRUE(motors_.enable().ok());
  ASSERT_TRUE(motors_.command_faults().fail(ErrorCode::kTimeout, 2).ok());
  EXPECT_EQ(motors_.set_velocity({1, 1}).error().code, ErrorCode::kTimeout);
  EXPECT_EQ(motors_.set_velocity({1, 1}).error().code, ErrorCode::kTimeout);
  EXPECT_TRUE(motors_.set_velocity({1, 1}).ok());
}

TEST_F(MockMotorControllerTest, CommandRejectedForNotEnabledStillCountsAsACall) {
  ASSERT_TRUE(motors_.command_faults().fail(ErrorCode::kTimeout).ok());
  EXPECT_EQ(motors_.set_velocity({1, 1}).error().code, ErrorCode::kStopped);
  ASSERT_TRUE(motors_.enable().ok());
  EXPECT_TRUE(motors_.set_velocity({1, 1}).ok());
}

TEST_F(MockMotorControllerTest, DisconnectedLinkFailsCommandsAndEnableUntilReconnect) {
  ASSERT_TRUE(motors_.enable().ok());
  ASSERT_TRUE(motors_.command_faults().disconnect().ok());
  EXPECT_EQ(motors_.set_velocity({1, 1}).error().code, ErrorCode::kDisconnected);
  EXPECT_EQ(motors_.enable().error().code, ErrorCode::kDisconnected);
  EXPECT_EQ(motors_.estop().error().code, ErrorCode::kDisconnected);
  motors_.command_faults().reconnect();
  EXPECT_TRUE(motors_.set_velocity({1, 1}).ok());
}

// --- state faults -------------------------------------------------------------------------

TEST_F(MockMotorControllerTest, DroppedStateReplyWouldBlock) {
  ASSERT_TRUE(motors_.state_faults().drop().ok());
  EXPECT_EQ(motors_.state().error().code, ErrorCode::kWouldBlock);
  EXPECT_TRUE(motors_.state().ok());
}

TEST_F(MockMotorControllerTest, DelayedStateStampLagsTheClock) {
  ASSERT_TRUE(motors_.state_faults().delay(20 * kNanosPerMilli).ok());
  clock_.advance(kNanosPerSecond);
  EXPECT_EQ(state().stamp_ns, clock_.now_ns() - 20 * kNanosPerMilli);
}

TEST_F(MockMotorControllerTest, StuckStateFreezesVelocityAndEncoderButNotTheStamp) {
  enable_and_drive(500, 500);
  clock_.advance(kNanosPerSecond);
  ASSERT_EQ(state().encoder_counts[kL], 500);
  ASSERT_TRUE(motors_.state_faults().stick().ok());
  ASSERT_TRUE(motors_.set_velocity({100, 100}).ok());
  clock_.advance(kNanosPerSecond);
  const MotorState s = state();
  EXPECT_EQ(s.encoder_counts[kL], 500);
  EXPECT_EQ(s.velocity_mm_s[kL], 500);
  EXPECT_EQ(s.stamp_ns, clock_.now_ns());
}

TEST_F(MockMotorControllerTest, TheModelKeepsRunningWhileStateIsStuck) {
  enable_and_drive(500, 500);
  ASSERT_TRUE(motors_.state_faults().stick().ok());
  static_cast<void>(motors_.state());
  clock_.advance(kNanosPerSecond);
  motors_.state_faults().unstick();
  EXPECT_EQ(state().encoder_counts[kL], 500);
}

TEST_F(MockMotorControllerTest, InjectedStateErrorIsReturnedForTheNextNCalls) {
  ASSERT_TRUE(motors_.state_faults().fail(ErrorCode::kBadData).ok());
  EXPECT_EQ(motors_.state().error().code, ErrorCode::kBadData);
  EXPECT_TRUE(motors_.state().ok());
}

TEST_F(MockMotorControllerTest, DisconnectedStateFailsUntilReconnect) {
  ASSERT_TRUE(motors_.state_faults().disconnect().ok());
  EXPECT_EQ(motors_.state().error().code, ErrorCode::kDisconnected);
  EXPECT_EQ(motors_.state().error().code, ErrorCode::kDisconnected);
  motors_.state_faults().reconnect();
  EXPECT_TRUE(motors_.state().ok());
}

TEST_F(MockMotorControllerTest, SetVelocityAndStateMakeNoAllocation) {
  ASSERT_TRUE(motors_.enable().ok());
  ASSERT_TRUE(motors_.state_faults().stick(500).ok());
  test::expect_no_allocations(
      [&] {
        for (std::int32_t i = 0; i < 1000; ++i) {
          clock_.advance(kNanosPerMilli);
          static_cast<void>(motors_.set_velocity({i, -i}));
          static_cast<void>(motors_.state());
        }
      },
      "MockMotorController::set_velocity/state");
}

}  // namespace
}  // namespace ge::hal::mock
