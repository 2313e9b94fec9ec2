// Encoder fault detection in MotorControl (motor_control.hpp): a frozen encoder under hard
// drive and an implausible count jump latch kFaultEncoder and cut both sides' outputs.
#include <gtest/gtest.h>

#include "firmware/core/motor_control.hpp"
#include "firmware/virtual/sim_peripherals.hpp"

namespace ge::firmware {
namespace {

// Passes the model's counts through, or replaces one side's with a frozen or jumping value.
class FaultyEncoder final : public QuadratureEncoder {
 public:
  explicit FaultyEncoder(const QuadratureEncoder& real) noexcept : real_(real) {}
  enum class Mode { kHealthy, kFrozen, kJumping };
  void set_left(Mode m) noexcept {
    mode_ = m;
    frozen_ = real_.count(Side::kLeft);  // a cut wire holds the last count
  }
  [[nodiscard]] std::uint16_t count(Side side) const noexcept override {
    if (side == Side::kRight || mode_ == Mode::kHealthy) return real_.count(side);
    if (mode_ == Mode::kFrozen) return frozen_;
    jump_ = static_cast<std::uint16_t>(jump_ + 1000);  // ~150 m/s: no wheel does that
    return jump_;
  }

 private:
  const QuadratureEncoder& real_;
  Mode mode_ = Mode::kHealthy;
  std::uint16_t frozen_ = 0;
  mutable std::uint16_t jump_ = 0;
};

class EncoderFaultTest : public ::testing::Test {
 protected:
  EncoderFaultTest() { motors_.configure(SpeedLoopGains{}, DriveGeometry{}); }
  void run(int ticks, std::int32_t target, bool drive = true) {
    for (int i = 0; i < ticks; ++i) {
      drive_.step(0.001);
      motors_.tick(target, target, 20000, drive);
    }
  }
  sim::SimDrive drive_;
  FaultyEncoder encoder_{drive_};
  MotorControl motors_{drive_, encoder_};
};

TEST_F(EncoderFaultTest, HealthyEncodersNearFullSpeedRaiseNoFault) {
  run(2000, 1400);  // v_max is 1500 mm/s at full duty
  EXPECT_EQ(motors_.faults(Side::kLeft), 0);
  EXPECT_EQ(motors_.faults(Side::kRight), 0);
  EXPECT_NEAR(drive_.speed_mm_s(Side::kLeft), 1400.0, 30.0);
}

TEST_F(EncoderFaultTest, AFrozenEncoderUnderHardDriveFaultsAfterTheStallTimeAndCutsBothSides) {
  encoder_.set_left(FaultyEncoder::Mode::kFrozen);
  run(static_cast<int>(MotorControl::kStallTicks) - 1, 600);
  EXPECT_EQ(motors_.faults(Side::kLeft), 0);  // the loop has not been at >= 50 % that long
  run(200, 600);
  EXPECT_EQ(motors_.faults(Side::kLeft), proto::kFaultEncoder);
  EXPECT_EQ(motors_.faults(Side::kRight), 0);
  EXPECT_EQ(drive_.duty_q15(Side::kLeft), 0);
  EXPECT_EQ(drive_.duty_q15(Side::kRight), 0);
  run(100, 600);  // latched: the targets no longer drive anything
  EXPECT_EQ(drive_.duty_q15(Side::kRight), 0);
}

TEST_F(EncoderFaultTest, AFrozenEncoderAtRestIsNoFault) {
  encoder_.set_left(FaultyEncoder::Mode::kFrozen);
  run(1000, 0);
  EXPECT_EQ(motors_.faults(Side::kLeft), 0);
}

TEST_F(EncoderFaultTest, AnImplausibleCountJumpFaultsOnTheFirstTickEvenUndriven) {
  encoder_.set_left(FaultyEncoder::Mode::kJumping);
  run(1, 0, false);
  EXPECT_EQ(motors_.faults(Side::kLeft), proto::kFaultEncoder);
  run(10, 600);
  EXPECT_EQ(drive_.duty_q15(Side::kLeft), 0);
  EXPECT_EQ(drive_.duty_q15(Side::kRight), 0);
}

TEST_F(EncoderFaultTest, ClearFaultsReleasesTheOutputsOnceTheEncoderIsHealthy) {
  encoder_.set_left(FaultyEncoder::Mode::kJumping);
  run(5, 600);
  ASSERT_TRUE(motors_.faulted());
  encoder_.set_left(FaultyEncoder::Mode::kHealthy);
  run(5, 600);
  EXPECT_TRUE(motors_.faulted());  // latched until cleared
  motors_.clear_faults();
  run(500, 600);
  EXPECT_FALSE(motors_.faulted());
  EXPECT_NEAR(drive_.speed_mm_s(Side::kLeft), 600.0, 20.0);
}

}  // namespace
}  // namespace ge::firmware
