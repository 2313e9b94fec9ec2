#pragma once
// Inertial measurement unit: accelerometer, gyroscope and (where the device estimates it)
// attitude. Integer SI-derived units, named in every field.

#include <array>
#include <cstdint>

#include "host/core/clock.hpp"
#include "host/core/result.hpp"

namespace ge::hal {

struct ImuSample {
  core::Nanos stamp_ns = 0;
  std::array<std::int32_t, 3> accel_mm_s2{};  // x forward, y left, z up (robot frame)
  std::array<std::int32_t, 3> gyro_mrad_s{};  // rates about x, y, z
  std::int32_t roll_mrad = 0;
  std::int32_t pitch_mrad = 0;
  std::int32_t yaw_mrad = 0;
  bool attitude_valid = false;  // false when the device gives no attitude
};

class Imu {
 public:
  virtual ~Imu() = default;
  // Latest sample. Errors: kWouldBlock (none yet), kDisconnected, kBadData, kIo.
  [[nodiscard]] virtual core::Result<ImuSample> read() noexcept = 0;
};

}  // namespace ge::hal
