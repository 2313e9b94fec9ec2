// HC-SR04 echo timing (pure) and the array driver over mock GPIO lines with scripted edges.

#include <gtest/gtest.h>

#include <array>

#include "hal/linux/hcsr04_array.hpp"
#include "hal/linux/hcsr04_echo_timer.hpp"
#include "hal/mock/mock_gpio_line.hpp"

namespace ge::hal {
namespace {

using core::kNanosPerMicro;
using core::kNanosPerMilli;
using hcsr04::EchoLimits;
using hcsr04::EchoTimer;

TEST(Hcsr04EchoTimer, FiftyEightMicrosecondsIsOneCentimetreAtTwentyDegrees) {
  EXPECT_NEAR(hcsr04::speed_of_sound_mm_per_us(20.0), 0.3434, 0.0002);
  EXPECT_EQ(hcsr04::echo_width_to_mm(58 * kNanosPerMicro, 20.0), 10u);
  EXPECT_EQ(hcsr04::echo_width_to_mm(5800 * kNanosPerMicro, 20.0), 995u);
}

TEST(Hcsr04EchoTimer, TheSpeedOfSoundIsCorrectedForTemperature) {
  // 1 m at 20 C is a 5828 us pulse; at 0 C the same pulse reads ~3.5 % shorter.
  const core::Nanos width = 5828 * kNanosPerMicro;
  EXPECT_EQ(hcsr04::echo_width_to_mm(width, 20.0), 1000u);
  EXPECT_EQ(hcsr04::echo_width_to_mm(width, 0.0), 965u);
  EXPECT_EQ(hcsr04::echo_width_to_mm(width, 40.0), 1034u);
}

TEST(Hcsr04EchoTimer, ARiseAndFallGiveAValidRangeStampedAtTheRise) {
  EchoTimer t(EchoLimits{});
  EXPECT_FALSE(t.on_trigger(1000, false));
  EXPECT_FALSE(t.on_edge({Edge::kRising, 1000 + 450 * kNanosPerMicro}));
  const auto r = t.on_edge({Edge::kFalling, 1000 + (450 + 2912) * kNanosPerMicro});
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->status, RangeStatus::kValid);
  EXPECT_EQ(r->range_mm, 500u);
  EXPECT_EQ(r->stamp_ns, 1000 + 450 * kNanosPerMicro);
  EXPECT_FALSE(t.waiting());
}

TEST(Hcsr04EchoTimer, ALongPulseIsNoEchoAndAShortOneTooClose) {
  EchoTimer t(EchoLimits{});
  (void)t.on_trigger(0, false);
  (void)t.on_edge({Edge::kRising, 500 * kNanosPerMicro});
  EXPECT_EQ(t.on_edge({Edge::kFalling, 38500 * kNanosPerMicro})->status, RangeStatus::kNoEcho);
  (void)t.on_trigger(0, false);
  (void)t.on_edge({Edge::kRising, 500 * kNanosPerMicro});
  const auto close = t.on_edge({Edge::kFalling, 600 * kNanosPerMicro});  // 17 mm
  EXPECT_EQ(close->status, RangeStatus::kTooClose);
  EXPECT_EQ(close->range_mm, 17u);
}

TEST(Hcsr04EchoTimer, BeyondMaxRangeIsNoEcho) {
  EchoLimits l;
  l.max_mm = 2000;
  EchoTimer t(l);
  (void)t.on_trigger(0, false);
  (void)t.on_edge({Edge::kRising, 0});
  EXPECT_EQ(t.on_edge({Edge::kFalling, 20 * kNanosPerMilli})->status, RangeStatus::kNoEcho);
}

TEST(Hcsr04EchoTimer, StuckLinesAndMissingPulsesAreFaults) {
  EchoTimer t(EchoLimits{});
  EXPECT_EQ(t.on_trigger(0, true)->status, RangeStatus::kFault);  // high before the ping
  (void)t.on_trigger(0, false);
  EXPECT_FALSE(t.on_timeout(9 * kNanosPerMilli));
  EXPECT_EQ(t.on_timeout(10 * kNanosPerMilli)->status, RangeStatus::kFault);  // never rose
  (void)t.on_trigger(0, false);
  (void)t.on_edge({Edge::kRising, kNanosPerMilli});
  EXPECT_EQ(t.on_timeout(46 * kNanosPerMilli)->status, RangeStatus::kFault);  // never fell
  (void)t.on_trigger(0, false);
  EXPECT_EQ(t.on_edge({Edge::kFalling, kNanosPerMilli})->status, RangeStatus::kFault);
}

class Hcsr04ArrayTest : public ::testing::Test {
 protected:
  Hcsr04ArrayTest() {
    sensors_[0] = {&trig_[0], &echo_[0], {}};
    sensors_[1] = {&trig_[1], &echo_[1], {}};
  }
  core::ManualClock clock_{core::kNanosPerSecond};
  std::array<mock::MockGpioLine, 2> trig_{mock::MockGpioLine(mock::GpioDirection::kOutput),
                                          mock::MockGpioLine(mock::GpioDirection::kOutput)};
  std::array<mock::MockGpioLine, 2> echo_{mock::MockGpioLine(mock::GpioDirection::kInput),
                                          mock::MockGpioLine(mock::GpioDirection::kInput)};
  std::array<linux_hal::Hcsr04Sensor, 2> sensors_{};
};

TEST_F(Hcsr04ArrayTest, SensorsFireInTurnAtLeastSixtyMillisecondsApart) {
  linux_hal::Hcsr04Array array(sensors_, clock_);
  const core::Nanos t0 = clock_.now_ns();
  ASSERT_TRUE(echo_[0].push_edge({Edge::kRising, t0 + 500 * kNanosPerMicro}).ok());
  ASSERT_TRUE(echo_[0].push_edge({Edge::kFalling, t0 + (500 + 5828) * kNanosPerMicro}).ok());
  ASSERT_TRUE(array.measure_next().ok());
  EXPECT_EQ(trig_[0].transition_count(), 2u);  // one pulse: up, down
  EXPECT_EQ(trig_[1].transition_count(), 0u);
  EXPECT_EQ(array.measure_next().error().code, core::ErrorCode::kWouldBlock);
  clock_.advance(60 * kNanosPerMilli);
  ASSERT_TRUE(echo_[1].push_edge({Edge::kRising, clock_.now_ns() + 500 * kNanosPerMicro}).ok());
  ASSERT_TRUE(echo_[1].push_edge({Edge::kFalling, clock_.now_ns() + 40 * kNanosPerMilli}).ok());
  ASSERT_TRUE(array.measure_next().ok());
  EXPECT_EQ(trig_[1].transition_count(), 2u);

  std::array<RangeReading, 2> out{};
  ASSERT_TRUE(array.read(out).ok());
  EXPECT_EQ(out[0].status, RangeStatus::kValid);
  EXPECT_EQ(out[0].range_mm, 1000u);
  EXPECT_EQ(out[1].status, RangeStatus::kNoEcho);
  EXPECT_EQ(array.no_echo_count(1), 1u);
}

TEST_F(Hcsr04ArrayTest, ASilentSensorAndAStuckHighLineAreCountedFaults) {
  linux_hal::Hcsr04Array array(sensors_, clock_);
  ASSERT_TRUE(array.measure_next().ok());  // sensor 0: no edge at all
  echo_[1].set_level(true);                // sensor 1: stuck high
  clock_.advance(60 * kNanosPerMilli);
  ASSERT_TRUE(array.measure_next().ok());
  std::array<RangeReading, 2> out{};
  ASSERT_TRUE(array.read(out).ok());
  EXPECT_EQ(out[0].status, RangeStatus::kFault);
  EXPECT_EQ(out[1].status, RangeStatus::kFault);
  EXPECT_EQ(array.fault_count(0), 1u);
  EXPECT_EQ(array.fault_count(1), 1u);
  // The sensor comes back: a good echo reads valid again.
  echo_[1].set_level(false);
  clock_.advance(60 * kNanosPerMilli);
  ASSERT_TRUE(echo_[0].push_edge({Edge::kRising, clock_.now_ns() + kNanosPerMilli}).ok());
  ASSERT_TRUE(echo_[0].push_edge({Edge::kFalling, clock_.now_ns() + 4 * kNanosPerMilli}).ok());
  ASSERT_TRUE(array.measure_next().ok());
  ASSERT_TRUE(array.read(out).ok());
  EXPECT_EQ(out[0].status, RangeStatus::kValid);
  EXPECT_EQ(out[0].range_mm, 515u);
}

TEST_F(Hcsr04ArrayTest, ReadNeedsRoomForEverySensor) {
  linux_hal::Hcsr04Array array(sensors_, clock_);
  std::array<RangeReading, 1> small{};
  EXPECT_EQ(array.read(small).error().code, core::ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace ge::hal
