#pragma once
// One side's speed loop, run at 1 kHz: an acceleration-limited set-point ramp, then a PI
// controller with conditional-integration anti-windup (the integrator stops when the
// output is saturated in the direction the error pushes), output duty Q15.
//
// Q formats: speeds mm/s (int32); set-point ramp Q16 mm/s so that small accelerations
// (e.g. 300 mm/s^2 = 0.3 mm/s per tick) do not round away; gains Q16 duty-Q15 per mm/s
// (kp) and per mm/s*s (ki); integrator Q16 duty-Q15.

#include <cstdint>

namespace ge::firmware {

inline constexpr std::int32_t kSpeedLoopHz = 1000;
inline constexpr std::int32_t kDutyMaxQ15 = 32767;

struct SpeedLoopGains {
  // 30 duty LSB per mm/s: with a 1500 mm/s-at-full-duty motor the loop gain is 1.4, a
  // closed-loop time constant of ~60 ms against an 80 ms motor.
  std::int32_t kp_q16 = 30 * 65536;
  std::int32_t ki_q16 = 375 * 65536;  // kp / tau: the PI zero cancels the motor pole
};

class SpeedLoop {
 public:
  void set_gains(const SpeedLoopGains& g) noexcept { gains_ = g; }
  // Steps the loop by one 1 kHz tick. accel_mm_s2 bounds how fast the set-point follows
  // target_mm_s (the failsafe passes its own deceleration). Returns duty Q15.
  [[nodiscard]] std::int16_t step(std::int32_t target_mm_s, std::int32_t measured_mm_s,
                                  std::int32_t accel_mm_s2) noexcept;
  // Output off and state cleared (e-stop, disarm): the next step starts from rest.
  void reset() noexcept;
  // Set-point follows the measured speed from here on (after an e-stop release, so a
  // still-rolling robot is not yanked).
  [[nodiscard]] std::int32_t setpoint_mm_s() const noexcept {
    return static_cast<std::int32_t>(setpoint_q16_ >> 16);
  }
  [[nodiscard]] std::int16_t duty_q15() const noexcept { return duty_q15_; }

 private:
  SpeedLoopGains gains_{};
  std::int64_t setpoint_q16_ = 0;
  std::int64_t integral_q16_ = 0;
  std::int16_t duty_q15_ = 0;
};

}  // namespace ge::firmware
