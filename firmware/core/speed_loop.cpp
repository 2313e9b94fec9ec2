#include "firmware/core/speed_loop.hpp"

#include "firmware/core/fixed_math.hpp"

namespace ge::firmware {

void SpeedLoop::reset() noexcept {
  setpoint_q16_ = 0;
  integral_q16_ = 0;
  duty_q15_ = 0;
}

std::int16_t SpeedLoop::step(std::int32_t target_mm_s, std::int32_t measured_mm_s,
                             std::int32_t accel_mm_s2) noexcept {
  const std::int64_t target_q16 = static_cast<std::int64_t>(target_mm_s) << 16;
  const std::int64_t max_step_q16 = (static_cast<std::int64_t>(accel_mm_s2) << 16) / kSpeedLoopHz;
  const std::int64_t delta = target_q16 - setpoint_q16_;
  setpoint_q16_ +=
      delta > max_step_q16 ? max_step_q16 : (delta < -max_step_q16 ? -max_step_q16 : delta);

  const std::int64_t error_mm_s = (setpoint_q16_ >> 16) - measured_mm_s;
  const std::int64_t p_q16 = gains_.kp_q16 * error_mm_s;
  const std::int64_t i_step_q16 = gains_.ki_q16 * error_mm_s / kSpeedLoopHz;
  constexpr std::int64_t kLimitQ16 = static_cast<std::int64_t>(kDutyMaxQ15) << 16;

  const std::int64_t unsat = p_q16 + integral_q16_ + i_step_q16;
  const bool saturated_high = unsat > kLimitQ16;
  const bool saturated_low = unsat < -kLimitQ16;
  // Conditional integration: integrate unless the output is already pinned and the error
  // would pin it harder. The integrator is also bounded to the output range on its own.
  if (!(saturated_high && i_step_q16 > 0) && !(saturated_low && i_step_q16 < 0)) {
    integral_q16_ += i_step_q16;
    if (integral_q16_ > kLimitQ16) integral_q16_ = kLimitQ16;
    if (integral_q16_ < -kLimitQ16) integral_q16_ = -kLimitQ16;
  }
  const std::int64_t out_q16 = p_q16 + integral_q16_;
  const std::int64_t out = out_q16 >> 16;
  duty_q15_ = static_cast<std::int16_t>(
      out > kDutyMaxQ15 ? kDutyMaxQ15 : (out < -kDutyMaxQ15 ? -kDutyMaxQ15 : out));
  return duty_q15_;
}

}  // namespace ge::firmware
