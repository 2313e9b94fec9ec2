#include "firmware/core/motor_control.hpp"

namespace ge::firmware {

MotorControl::MotorControl(MotorPwm& pwm, QuadratureEncoder& encoders) noexcept
    : pwm_(pwm), encoders_(encoders) {
  last_raw_ = {encoders_.count(Side::kLeft), encoders_.count(Side::kRight)};
}

void MotorControl::configure(const SpeedLoopGains& gains, const DriveGeometry& geometry) noexcept {
  geometry_ = geometry;
  for (auto& l : loops_) l.set_gains(gains);
}

void MotorControl::cut() noexcept {
  for (std::size_t s = 0; s < 2; ++s) {
    loops_[s].reset();
    duty_q15_[s] = 0;
  }
  pwm_.set_duty(Side::kLeft, 0);
  pwm_.set_duty(Side::kRight, 0);
}

bool MotorControl::stopped() const noexcept {
  constexpr std::int32_t kStillMmS = 20;  // below one count per window at the default scale
  for (std::size_t s = 0; s < 2; ++s) {
    if (loops_[s].setpoint_mm_s() != 0) return false;
    if (velocity_mm_s_[s] > kStillMmS || velocity_mm_s_[s] < -kStillMmS) return false;
  }
  return true;
}

void MotorControl::tick(std::int32_t left_target_mm_s, std::int32_t right_target_mm_s,
                        std::int32_t accel_mm_s2, bool drive) noexcept {
  const std::array<std::int32_t, 2> targets{left_target_mm_s, right_target_mm_s};
  const std::size_t oldest = (history_pos_ + 1) % kVelocityWindowTicks;
  for (std::size_t s = 0; s < 2; ++s) {
    const auto side = static_cast<Side>(s);
    const std::uint16_t raw = encoders_.count(side);
    // Modulo-2^16 difference, read as signed: correct while |delta| < 2^15 per tick.
    counts_[s] += static_cast<std::int16_t>(static_cast<std::uint16_t>(raw - last_raw_[s]));
    last_raw_[s] = raw;
    history_[s][history_pos_] = counts_[s];
    // counts over the window -> counts/s -> mm/s (Q16 scale removed last, rounded).
    const std::int64_t window_counts = counts_[s] - history_[s][oldest];
    const std::int64_t counts_per_s =
        window_counts * kSpeedLoopHz / static_cast<std::int64_t>(kVelocityWindowTicks - 1);
    velocity_mm_s_[s] = static_cast<std::int32_t>(
        (counts_per_s * geometry_.mm_per_count_q16 + (counts_per_s >= 0 ? 32768 : -32768)) >> 16);
    if (drive) {
      duty_q15_[s] = loops_[s].step(targets[s], velocity_mm_s_[s], accel_mm_s2);
    } else {
      loops_[s].reset();
      duty_q15_[s] = 0;
    }
    pwm_.set_duty(side, duty_q15_[s]);
  }
  history_pos_ = (history_pos_ + 1) % kVelocityWindowTicks;
}

}  // namespace ge::firmware
