#include "firmware/core/motor_control.hpp"

namespace ge::firmware {

MotorControl::MotorControl(MotorPwm& pwm, QuadratureEncoder& encoders) noexcept
    : pwm_(pwm), encoders_(encoders) {
  last_raw_ = {encoders_.count(Side::kLeft), encoders_.count(Side::kRight)};
}

void MotorControl::configure(const SpeedLoopGains& gains, const DriveGeometry& geometry) noexcept {
  geometry_ = geometry;
  for (auto& l : loops_) l.set_gains(gains);
  // kMaxPlausibleSpeedMmS in counts per tick, rounded up, and at least 2 counts so that
  // one count of jitter on a coarse encoder is never a fault.
  const std::int64_t per_tick =
      (static_cast<std::int64_t>(kMaxPlausibleSpeedMmS) * 65536 + kSpeedLoopHz - 1) / kSpeedLoopHz;
  const std::int64_t q16 = geometry_.mm_per_count_q16 > 0 ? geometry_.mm_per_count_q16 : 1;
  const std::int64_t counts = (per_tick + q16 - 1) / q16;
  max_counts_per_tick_ = static_cast<std::int32_t>(counts < 2 ? 2 : counts);
}

void MotorControl::clear_faults() noexcept {
  faults_ = {};
  stall_ticks_ = {};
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
    const std::int16_t delta =
        static_cast<std::int16_t>(static_cast<std::uint16_t>(raw - last_raw_[s]));
    counts_[s] += delta;
    last_raw_[s] = raw;
    if (delta > max_counts_per_tick_ || delta < -max_counts_per_tick_)
      faults_[s] |= proto::kFaultEncoder;
    // The duty of the previous tick is what moved (or did not move) the wheel.
    const bool driven_hard = duty_q15_[s] >= kStallDutyQ15 || duty_q15_[s] <= -kStallDutyQ15;
    stall_ticks_[s] = driven_hard && delta == 0 ? stall_ticks_[s] + 1 : 0;
    if (stall_limit_ticks_ != 0 && stall_ticks_[s] >= stall_limit_ticks_)
      faults_[s] |= proto::kFaultEncoder;
    history_[s][history_pos_] = counts_[s];
    // counts over the window -> counts/s -> mm/s (Q16 scale removed last, rounded).
    const std::int64_t window_counts = counts_[s] - history_[s][oldest];
    const std::int64_t counts_per_s =
        window_counts * kSpeedLoopHz / static_cast<std::int64_t>(kVelocityWindowTicks - 1);
    velocity_mm_s_[s] = static_cast<std::int32_t>(
        (counts_per_s * geometry_.mm_per_count_q16 + (counts_per_s >= 0 ? 32768 : -32768)) >> 16);
    if (drive && !faulted()) {
      duty_q15_[s] = loops_[s].step(targets[s], velocity_mm_s_[s], accel_mm_s2);
    } else {
      loops_[s].reset();
      duty_q15_[s] = 0;
    }
    pwm_.set_duty(side, duty_q15_[s]);
  }
  // A fault found on the right side this tick: the left side was already driven. Cut it
  // now rather than one tick later.
  if (faulted() && duty_q15_[0] != 0) {
    loops_[0].reset();
    duty_q15_[0] = 0;
    pwm_.set_duty(Side::kLeft, 0);
  }
  history_pos_ = (history_pos_ + 1) % kVelocityWindowTicks;
}

}  // namespace ge::firmware
