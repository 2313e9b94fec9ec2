// The 1 kHz PI speed loop against a first-order motor model (SimDrive: v_max 1500 mm/s at
// full duty, tau 80 ms, 0.155 mm per encoder count).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "firmware/core/motor_control.hpp"
#include "firmware/virtual/sim_peripherals.hpp"

namespace ge::firmware {
namespace {

class SpeedLoopTest : public ::testing::Test {
 protected:
  // Runs n ticks toward target; returns the peak speed seen on the left side.
  double run(int ticks, std::int32_t target, std::int32_t accel = 20000) {
    double peak = 0;
    for (int i = 0; i < ticks; ++i) {
      drive_.step(0.001);
      motors_.tick(target, target, accel, true);
      peak = std::max(peak, drive_.speed_mm_s(Side::kLeft));
    }
    return peak;
  }
  sim::SimDrive drive_;
  MotorControl motors_{drive_, drive_};
};

TEST_F(SpeedLoopTest, StepResponseSettlesWithoutSteadyStateErrorOrMuchOvershoot) {
  motors_.configure(SpeedLoopGains{}, DriveGeometry{});
  const double peak = run(500, 600);
  EXPECT_NEAR(drive_.speed_mm_s(Side::kLeft), 600.0, 15.0);  // within 2.5% after 0.5 s
  EXPECT_LT(peak, 600.0 * 1.10);                             // under 10% overshoot
  run(500, 600);
  EXPECT_NEAR(motors_.velocity_mm_s(Side::kLeft), 600, 20);  // estimate agrees
}

TEST_F(SpeedLoopTest, ReachesNinetyPercentWithin200ms) {
  motors_.configure(SpeedLoopGains{}, DriveGeometry{});
  run(200, 600);
  EXPECT_GT(drive_.speed_mm_s(Side::kLeft), 540.0);
}

TEST_F(SpeedLoopTest, AccelerationLimitBoundsTheSetPointSlope) {
  motors_.configure(SpeedLoopGains{}, DriveGeometry{});
  run(100, 1000, 1000);  // 1000 mm/s^2 for 100 ms -> set-point 100 mm/s
  EXPECT_NEAR(motors_.setpoint_mm_s(Side::kLeft), 100, 1);
  EXPECT_LT(drive_.speed_mm_s(Side::kLeft), 110.0);
}

TEST_F(SpeedLoopTest, AntiWindupLimitsOvershootAfterABlockedWheelIsReleased) {
  motors_.configure(SpeedLoopGains{}, DriveGeometry{});
  motors_.set_stall_ticks(0);  // the loop alone: the stall fault has its own tests
  drive_.set_blocked(Side::kLeft, true);
  run(2000, 500);                                               // 2 s pinned at full duty
  EXPECT_GE(motors_.duty_q15(Side::kLeft), kDutyMaxQ15 - 400);  // pinned at the limit
  drive_.set_blocked(Side::kLeft, false);
  const double peak = run(1000, 500);
  // Without anti-windup the 2 s of integrated error would drive it to v_max (1500 mm/s).
  EXPECT_LT(peak, 500.0 * 1.6);
  EXPECT_NEAR(drive_.speed_mm_s(Side::kLeft), 500.0, 15.0);
}

TEST_F(SpeedLoopTest, CutZeroesTheOutputAtOnce) {
  motors_.configure(SpeedLoopGains{}, DriveGeometry{});
  run(300, 800);
  motors_.cut();
  EXPECT_EQ(drive_.duty_q15(Side::kLeft), 0);
  EXPECT_EQ(drive_.duty_q15(Side::kRight), 0);
}

TEST_F(SpeedLoopTest, EncoderWrapAroundIsAccumulated) {
  motors_.configure(SpeedLoopGains{}, DriveGeometry{});
  run(15000, 1000);  // ~15 m at 0.155 mm/count: ~96000 counts, the 16-bit counter wraps
  EXPECT_GT(motors_.encoder_counts(Side::kLeft), 90000);
}

}  // namespace
}  // namespace ge::firmware
