#pragma once
// InvenSense MPU-6050 over I2C (register map RM-MPU-6000A-00 rev 4.2): wake from sleep,
// sample rate, DLPF, full-scale ranges, and a 14-byte burst read of the big-endian
// accel/temperature/gyro registers, scaled to mg, mrad/s and Q16 rad/s.

#include <array>
#include <cstdint>

#include "firmware/core/peripherals.hpp"

namespace ge::firmware {

namespace mpu6050 {
inline constexpr std::uint8_t kDefaultAddress = 0x68;  // AD0 low
inline constexpr std::uint8_t kRegSmplrtDiv = 0x19;
inline constexpr std::uint8_t kRegConfig = 0x1A;
inline constexpr std::uint8_t kRegGyroConfig = 0x1B;
inline constexpr std::uint8_t kRegAccelConfig = 0x1C;
inline constexpr std::uint8_t kRegAccelXoutH = 0x3B;  // burst start: ax ay az temp gx gy gz
inline constexpr std::uint8_t kRegPwrMgmt1 = 0x6B;
inline constexpr std::uint8_t kRegWhoAmI = 0x75;
inline constexpr std::uint8_t kWhoAmIValue = 0x68;
inline constexpr std::uint8_t kPwrMgmt1ClockPllGyroX = 0x01;  // SLEEP cleared, PLL clock
}  // namespace mpu6050

struct Mpu6050Config {
  std::uint8_t address = mpu6050::kDefaultAddress;
  std::uint8_t sample_rate_div = 9;  // 1 kHz / (1 + 9) = 100 Hz (with the DLPF on)
  std::uint8_t dlpf_cfg = 3;         // 44 Hz accel / 42 Hz gyro bandwidth
  std::uint8_t gyro_fs_sel = 1;      // 0..3: +-250, 500, 1000, 2000 deg/s
  std::uint8_t accel_afs_sel = 1;    // 0..3: +-2, 4, 8, 16 g
};

struct ImuSampleFixed {
  std::array<std::int32_t, 3> accel_mg{};
  std::array<std::int32_t, 3> gyro_rad_s_q16{};
  std::array<std::int32_t, 3> gyro_mrad_s{};
  std::int32_t temperature_cdeg = 0;
};

// Raw register counts to units. Accel: 16384 LSB/g at +-2 g, halving per range step.
// Gyro: 131 LSB/(deg/s) at +-250 deg/s, halving per step; 1 LSB = pi/180/131 rad/s =
// 2235.2 / 2^24 rad/s (Q24 constant, so the Q16 result keeps its fraction).
[[nodiscard]] constexpr std::int32_t mpu_accel_mg(std::int16_t raw, std::uint8_t afs) noexcept {
  return static_cast<std::int32_t>((static_cast<std::int64_t>(raw) * 1000 * (1 << afs)) / 16384);
}
[[nodiscard]] constexpr std::int32_t mpu_gyro_rad_s_q16(std::int16_t raw,
                                                        std::uint8_t fs) noexcept {
  return static_cast<std::int32_t>((static_cast<std::int64_t>(raw) * 2235 * (1 << fs)) / 256);
}
[[nodiscard]] constexpr std::int32_t mpu_temp_cdeg(std::int16_t raw) noexcept {
  return raw * 100 / 340 + 3653;  // datasheet: T = raw / 340 + 36.53 degC
}

class Mpu6050 {
 public:
  explicit Mpu6050(I2cBus& bus) noexcept : bus_(bus) {}

  // Checks WHO_AM_I, wakes the part and sets rate, filter and ranges. False when the part
  // does not answer or answers wrongly (the node then reports kNodeFaultImuMissing).
  [[nodiscard]] bool init(const Mpu6050Config& config) noexcept;
  // One burst read. False on a bus error (the previous sample stays the latest).
  [[nodiscard]] bool read(ImuSampleFixed& out) noexcept;
  [[nodiscard]] bool present() const noexcept { return present_; }

 private:
  [[nodiscard]] bool write_reg(std::uint8_t reg, std::uint8_t value) noexcept;

  I2cBus& bus_;
  Mpu6050Config config_{};
  bool present_ = false;
};

}  // namespace ge::firmware
