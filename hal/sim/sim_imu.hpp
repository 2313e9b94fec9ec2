#pragma once
// SimImu: attitude, gyro and accelerometer of the simulated base, from its true motion.
// The base moves on the floor plane, so roll and pitch are 0 and the accelerometer reads
// gravity on z (specific force, +9807 mm/s^2 up) plus the forward acceleration on x and the
// centripetal one (forward speed * yaw rate) on y. Each axis gets a constant bias drawn from
// the seed (uniform within ImuModel's bias bounds) and white Gaussian noise; the yaw
// estimate drifts with the integrated z-gyro bias, as an AHRS without a magnetometer does.
// Faults: script faults() (every read): drop = kWouldBlock; stuck = the last sample again.

#include <array>
#include <optional>

#include "hal/imu.hpp"
#include "hal/mock/fault_script.hpp"
#include "hal/sim/rng.hpp"
#include "hal/sim/sim_world.hpp"

namespace ge::hal::sim {

class SimImu final : public Imu {
 public:
  explicit SimImu(const SimWorld& world);

  [[nodiscard]] core::Result<ImuSample> read() noexcept override;
  [[nodiscard]] mock::FaultScript& faults() noexcept { return faults_; }
  [[nodiscard]] const std::array<double, 3>& gyro_bias_mrad_s() const noexcept {
    return gyro_bias_;
  }

 private:
  const SimWorld& world_;
  Rng rng_;
  std::array<double, 3> gyro_bias_{};
  std::array<double, 3> accel_bias_{};
  std::optional<ImuSample> delivered_;
  mock::FaultScript faults_;
};

}  // namespace ge::hal::sim
