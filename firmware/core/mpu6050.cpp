#include "firmware/core/mpu6050.hpp"

#include "firmware/core/fixed_math.hpp"

namespace ge::firmware {

bool Mpu6050::write_reg(std::uint8_t reg, std::uint8_t value) noexcept {
  const std::array<std::uint8_t, 2> bytes{reg, value};
  return bus_.write(config_.address, bytes);
}

bool Mpu6050::init(const Mpu6050Config& config) noexcept {
  config_ = config;
  present_ = false;
  const std::array<std::uint8_t, 1> who_reg{mpu6050::kRegWhoAmI};
  std::array<std::uint8_t, 1> who{};
  if (!bus_.write_read(config_.address, who_reg, who) || who[0] != mpu6050::kWhoAmIValue)
    return false;
  // The part powers up asleep; waking first, since writes to the other registers are
  // ignored in sleep on some clones.
  if (!write_reg(mpu6050::kRegPwrMgmt1, mpu6050::kPwrMgmt1ClockPllGyroX)) return false;
  if (!write_reg(mpu6050::kRegSmplrtDiv, config_.sample_rate_div)) return false;
  if (!write_reg(mpu6050::kRegConfig, static_cast<std::uint8_t>(config_.dlpf_cfg & 0x07u)))
    return false;
  if (!write_reg(mpu6050::kRegGyroConfig,
                 static_cast<std::uint8_t>((config_.gyro_fs_sel & 3u) << 3)))
    return false;
  if (!write_reg(mpu6050::kRegAccelConfig,
                 static_cast<std::uint8_t>((config_.accel_afs_sel & 3u) << 3)))
    return false;
  present_ = true;
  return true;
}

bool Mpu6050::read(ImuSampleFixed& out) noexcept {
  const std::array<std::uint8_t, 1> start{mpu6050::kRegAccelXoutH};
  std::array<std::uint8_t, 14> b{};
  if (!bus_.write_read(config_.address, start, b)) return false;
  const auto be16 = [&b](std::size_t i) {
    return static_cast<std::int16_t>(static_cast<std::uint16_t>((b[i] << 8) | b[i + 1]));
  };
  for (std::size_t axis = 0; axis < 3; ++axis) {
    out.accel_mg[axis] = mpu_accel_mg(be16(2 * axis), config_.accel_afs_sel);
    const std::int16_t g = be16(8 + 2 * axis);
    out.gyro_rad_s_q16[axis] = mpu_gyro_rad_s_q16(g, config_.gyro_fs_sel);
    out.gyro_mrad_s[axis] = q16_to_milli(out.gyro_rad_s_q16[axis]);
  }
  out.temperature_cdeg = mpu_temp_cdeg(be16(6));
  return true;
}

}  // namespace ge::firmware
