#pragma once
// Both sides of a differential / tracked base: encoder accumulation and velocity estimate,
// one SpeedLoop per side, PWM out. Called at 1 kHz by the node.

#include <array>
#include <cstdint>

#include "firmware/core/peripherals.hpp"
#include "firmware/core/speed_loop.hpp"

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
};

}  // namespace ge::firmware
