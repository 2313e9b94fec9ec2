// MockJoystick: set or scripted inputs on the injected clock, and its faults (README.md).
#include "hal/mock/mock_joystick.hpp"

#include <gtest/gtest.h>

#include "tests/support/alloc_guard.hpp"

namespace ge::hal::mock {
namespace {

using core::ErrorCode;
using core::kNanosPerMilli;
using core::ManualClock;

JoystickInput at(core::Nanos t, std::int16_t x, std::int16_t y, std::uint32_t buttons = 0) {
  JoystickInput in;
  in.at_ns = t;
  in.axes_q15[0] = x;
  in.axes_q15[1] = y;
  in.buttons = buttons;
  return in;
}

class MockJoystickTest : public ::testing::Test {
 protected:
  ManualClock clock_{1000 * kNanosPerMilli};
  MockJoystick js_{clock_, 2, 4};
};

TEST_F(MockJoystickTest, ReadBeforeAnyInputWouldBlock) {
  EXPECT_EQ(js_.read().error().code, ErrorCode::kWouldBlock);
}

TEST_F(MockJoystickTest, SetInputsAreReadBackNormalisedAndStampedWhenSet) {
  ASSERT_TRUE(js_.set_axis(0, 16384).ok());
  ASSERT_TRUE(js_.set_axis(1, -40000).ok());  // clamped to -1
  ASSERT_TRUE(js_.set_button(2, true).ok());
  const core::Nanos set_at = clock_.now_ns();
  clock_.advance(5 * kNanosPerMilli);
  const auto s = js_.read();
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s->axis(0), 0.5, 1e-4);
  EXPECT_EQ(s->axes_q15[1], -JoystickState::kAxisOne);
  EXPECT_DOUBLE_EQ(s->axis(1), -1.0);
  EXPECT_TRUE(s->button(2));
  EXPECT_FALSE(s->button(0));
  EXPECT_TRUE(s->connected);
  EXPECT_EQ(s->axis_count, 2);
  EXPECT_EQ(s->button_count, 4);
  EXPECT_EQ(s->stamp_ns, set_at);
}

TEST_F(MockJoystickTest, IndicesBeyondTheCountsAreInvalid) {
  EXPECT_EQ(js_.set_axis(2, 0).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(js_.set_button(4, true).error().code, ErrorCode::kInvalidArgument);
}

TEST_F(MockJoystickTest, ScriptedInputsTakeEffectWhenTheClockReachesThem) {
  const core::Nanos t0 = clock_.now_ns();
  ASSERT_TRUE(js_.script(at(t0 + 10 * kNanosPerMilli, 1000, 0)).ok());
  ASSERT_TRUE(js_.script(at(t0 + 20 * kNanosPerMilli, 0, -1000, 0b1)).ok());
  EXPECT_EQ(js_.read().error().code, ErrorCode::kWouldBlock);
  clock_.advance(10 * kNanosPerMilli);
  auto s = js_.read();
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->axes_q15[0], 1000);
  EXPECT_EQ(s->stamp_ns, t0 + 10 * kNanosPerMilli);
  clock_.advance(15 * kNanosPerMilli);
  s = js_.read();
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->axes_q15[0], 0);
  EXPECT_EQ(s->axes_q15[1], -1000);
  EXPECT_TRUE(s->button(0));
  EXPECT_EQ(js_.script_pending(), 0u);
}

TEST_F(MockJoystickTest, AScriptOutOfTimeOrderIsRefused) {
  ASSERT_TRUE(js_.script(at(2000, 0, 0)).ok());
  EXPECT_EQ(js_.script(at(1000, 0, 0)).error().code, ErrorCode::kInvalidArgument);
}

TEST_F(MockJoystickTest, DisconnectIsReportedUntilReconnected) {
  ASSERT_TRUE(js_.set_axis(0, 100).ok());
  ASSERT_TRUE(js_.faults().disconnect().ok());
  EXPECT_EQ(js_.read().error().code, ErrorCode::kDisconnected);
  js_.faults().reconnect();
  const auto s = js_.read();
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s->connected);
  EXPECT_EQ(s->axes_q15[0], 100);
}

TEST_F(MockJoystickTest, ScriptedInputsHappenDuringADisconnectAndShowAfterIt) {
  ASSERT_TRUE(js_.set_axis(0, 100).ok());
  ASSERT_TRUE(js_.faults().disconnect().ok());
  ASSERT_TRUE(js_.script(at(clock_.now_ns() + 1, 555, 0)).ok());
  clock_.advance(1);
  EXPECT_EQ(js_.read().error().code, ErrorCode::kDisconnected);
  js_.faults().reconnect();
  EXPECT_EQ(js_.read()->axes_q15[0], 555);
}

TEST_F(MockJoystickTest, StuckRepeatsTheLastStateWithAFreshStamp) {
  ASSERT_TRUE(js_.set_axis(0, 100).ok());
  ASSERT_TRUE(js_.read().ok());
  ASSERT_TRUE(js_.faults().stick().ok());
  ASSERT_TRUE(js_.set_axis(0, 9000).ok());
  clock_.advance(7 * kNanosPerMilli);
  const auto s = js_.read();
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->axes_q15[0], 100);
  EXPECT_EQ(s->stamp_ns, clock_.now_ns());
}

TEST_F(MockJoystickTest, DropDelayAndErrorFaults) {
  ASSERT_TRUE(js_.set_axis(0, 100).ok());
  ASSERT_TRUE(js_.faults().drop().ok());
  EXPECT_EQ(js_.read().error().code, ErrorCode::kWouldBlock);
  ASSERT_TRUE(js_.faults().fail(ErrorCode::kIo).ok());
  EXPECT_EQ(js_.read().error().code, ErrorCode::kIo);
  ASSERT_TRUE(js_.faults().delay(3 * kNanosPerMilli).ok());
  const auto s = js_.read();
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->stamp_ns, 1000 * kNanosPerMilli - 3 * kNanosPerMilli);
}

TEST_F(MockJoystickTest, ReadAllocatesNothing) {
  ASSERT_TRUE(js_.set_axis(0, 1).ok());
  test::expect_no_allocations(
      [&] {
        for (int i = 0; i < 1000; ++i) {
          if (i % 10 == 0)
            (void)js_.script(at(clock_.now_ns() + 1, static_cast<std::int16_t>(i), 0));
          clock_.advance(1);
          (void)js_.read();
        }
      },
      "MockJoystick::read");
}

}  // namespace
}  // namespace ge::hal::mock
