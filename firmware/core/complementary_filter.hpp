#pragma once
// Complementary filter for roll and pitch: the gyro integrates fast motion, the
// accelerometer's gravity direction pulls out the gyro's drift (HMMR takes the attitude
// from its IMU to place the sonar base points in the image: floor subset identification).
//
//   angle_k = alpha * (angle_{k-1} + rate * dt) + (1 - alpha) * angle_accel
//   roll_accel = atan2(a_y, a_z),  pitch_accel = atan2(-a_x, sqrt(a_y^2 + a_z^2))
//
// Small-angle Euler rates (body rates used as Euler rates), as in the float reference the
// tests compare with. All Q formats named: angles and rates Q16 rad(/s), alpha Q15.

#include <cstdint>

namespace ge::firmware {

struct AttitudeQ16 {
  std::int32_t roll_q16 = 0;   // rad, Q16
  std::int32_t pitch_q16 = 0;  // rad, Q16
};

class ComplementaryFilter {
 public:
  // alpha_q15: weight of the gyro path per step; 0.98 at 100 Hz is a 0.5 s time constant.
  explicit ComplementaryFilter(std::int32_t alpha_q15 = 32113) noexcept : alpha_q15_(alpha_q15) {}

  // accel in any common unit (mg here), rates in rad/s Q16 about x (roll) and y (pitch).
  void update(std::int32_t ax, std::int32_t ay, std::int32_t az, std::int32_t gx_rad_s_q16,
              std::int32_t gy_rad_s_q16, std::uint32_t dt_us) noexcept;

  [[nodiscard]] AttitudeQ16 attitude() const noexcept { return att_; }
  [[nodiscard]] bool valid() const noexcept { return initialised_; }
  void reset() noexcept { initialised_ = false; }

 private:
  std::int32_t alpha_q15_;
  AttitudeQ16 att_{};
  bool initialised_ = false;
};

}  // namespace ge::firmware
