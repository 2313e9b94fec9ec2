#pragma once
// Both sides of a differential / tracked base: encoder accumulation and velocity estimate,
// one SpeedLoop per side, PWM out, encoder fault detection. Called at 1 kHz by the node.
//
// Encoder faults (proto::kFaultEncoder, latched per side until clear_faults()):
//  - frozen: |duty| >= kStallDutyQ15 for kStallTicks with not one count. A wheel driven at
//    half power moves within 300 ms unless the encoder (or its wire) is dead or the wheel
//    is blocked; either way driving on only heats the motor.
//  - implausible: more counts in one tick than kMaxPlausibleSpeedMmS allows (noise on the
//    lines, a broken counter, an emulator's free-running timer).
// A speed loop fed by a dead encoder winds up to full power, and with a garbage speed the
// failsafe ramp never sees "stopped", so a fault on either side cuts both sides' outputs
// (one wheel alone would spin the robot).

#include <array>
#include <cstdint>

#include "firmware/core/peripherals.hpp"
#include "firmware/core/speed_loop.hpp"
#include "proto/enums.hpp"

namespace ge::firmware {

struct DriveGeometry {
  // Surface travel per encoder count (x4 decoding), Q16 mm. Robot data, from the board
  // config: e.g. 65 mm wheel, 1320 counts/rev -> 0.1547 mm = 10138 in Q16.
  std::int32_t mm_per_count_q16 = 10138;
};

class MotorControl {
 public:
  // The velocity estimate differences the count over this many ticks (8 ms): one count per
  // tick would quantise speed to ~150 mm/s, eight to ~19 mm/s, and the loop lag stays
  // small against the 80 ms motor time constant.
  static constexpr std::size_t kVelocityWindowTicks = 8;
  static constexpr std::int16_t kStallDutyQ15 = 16384;  // 50 %
  static constexpr std::uint32_t kStallTicks = 300;     // 300 ms at 1 kHz
  static constexpr std::int32_t kMaxPlausibleSpeedMmS = 5000;

  MotorControl(MotorPwm& pwm, QuadratureEncoder& encoders) noexcept;

  void configure(const SpeedLoopGains& gains, const DriveGeometry& geometry) noexcept;

  // One 1 kHz tick: read encoders, estimate speed, run the loops toward the targets (each
  // ramped at accel_mm_s2), write PWM. drive == false: outputs 0 and loops reset.
  void tick(std::int32_t left_target_mm_s, std::int32_t right_target_mm_s, std::int32_t accel_mm_s2,
            bool drive) noexcept;
  // Outputs to 0 at once and loops reset (e-stop path; no ramp).
  void cut() noexcept;

  [[nodiscard]] std::int32_t velocity_mm_s(Side s) const noexcept { return velocity_mm_s_[idx(s)]; }
  [[nodiscard]] std::int32_t encoder_counts(Side s) const noexcept { return counts_[idx(s)]; }
  [[nodiscard]] std::int16_t duty_q15(Side s) const noexcept { return duty_q15_[idx(s)]; }
  [[nodiscard]] std::int32_t setpoint_mm_s(Side s) const noexcept {
    return loops_[idx(s)].setpoint_mm_s();
  }
  // True while a side's set-point has been ramped to 0 and its speed is (near) zero.
  [[nodiscard]] bool stopped() const noexcept;
  // proto::MotorFaultBit bits of a side (kFaultEncoder); outputs stay 0 while any is set.
  [[nodiscard]] std::uint16_t faults(Side s) const noexcept { return faults_[idx(s)]; }
  [[nodiscard]] bool faulted() const noexcept { return (faults_[0] | faults_[1]) != 0; }
  // Releases latched faults; a fault that persists latches again on its next tick.
  void clear_faults() noexcept;
  // Ticks of hard drive without a count before the frozen-encoder fault; 0 turns that
  // check off (a test of the loop itself against a blocked wheel).
  void set_stall_ticks(std::uint32_t ticks) noexcept { stall_limit_ticks_ = ticks; }

 private:
  static constexpr std::size_t idx(Side s) noexcept { return static_cast<std::size_t>(s); }

  MotorPwm& pwm_;
  QuadratureEncoder& encoders_;
  DriveGeometry geometry_{};
  std::array<SpeedLoop, 2> loops_{};
  std::array<std::uint16_t, 2> last_raw_{};
  std::array<std::int32_t, 2> counts_{};
  std::array<std::array<std::int32_t, kVelocityWindowTicks>, 2> history_{};
  std::size_t history_pos_ = 0;
  std::array<std::int32_t, 2> velocity_mm_s_{};
  std::array<std::int16_t, 2> duty_q15_{};
  std::array<std::uint16_t, 2> faults_{};
  std::array<std::uint32_t, 2> stall_ticks_{};
  std::int32_t max_counts_per_tick_ = 0;
  std::uint32_t stall_limit_ticks_ = kStallTicks;
};

}  // namespace ge::firmware
