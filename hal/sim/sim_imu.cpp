#include "hal/sim/sim_imu.hpp"

#include <cmath>

namespace ge::hal::sim {

namespace {
constexpr double kGravityMmS2 = 9806.65;

std::int32_t round_i32(double v) {
  return static_cast<std::int32_t>(std::lround(v));
}
}  // namespace

SimImu::SimImu(const SimWorld& world)
    : world_(world), rng_(make_rng(world.world().seed, Stream::kImu)) {
  const ImuModel& m = world.world().imu;
  for (double& b : gyro_bias_) b = rng_.uniform(-m.gyro_bias_mrad_s, m.gyro_bias_mrad_s);
  for (double& b : accel_bias_) b = rng_.uniform(-m.accel_bias_mm_s2, m.accel_bias_mm_s2);
}

core::Result<ImuSample> SimImu::read() noexcept {
  const mock::FaultAction fault = faults_.on_call();
  if (fault.disconnected) return mock::injected_disconnect();
  if (fault.error != core::ErrorCode::kOk) return mock::injected_error(fault.error);
  if (fault.drop) {
    return core::make_error(core::ErrorCode::kWouldBlock,
                            "SimImu::read: sample dropped (injected)");
  }
  const core::Nanos now = world_.now_ns();
  if (fault.stuck && delivered_) {
    ImuSample s = *delivered_;
    s.stamp_ns = now - fault.lag_ns;
    return s;
  }
  const ImuModel& m = world_.world().imu;
  const BaseState& b = world_.base();
  ImuSample s;
  s.stamp_ns = now - fault.lag_ns;
  const double accel[3] = {b.forward_accel_mm_s2, b.forward_mm_s * b.yaw_rate_rad_s, kGravityMmS2};
  const double gyro[3] = {0.0, 0.0, b.yaw_rate_rad_s * 1000.0};
  for (std::size_t i = 0; i < 3; ++i) {
    s.accel_mm_s2[i] = round_i32(accel[i] + accel_bias_[i] + m.accel_noise_mm_s2 * rng_.normal());
    s.gyro_mrad_s[i] = round_i32(gyro[i] + gyro_bias_[i] + m.gyro_noise_mrad_s * rng_.normal());
  }
  s.roll_mrad = round_i32(m.attitude_noise_mrad * rng_.normal());
  s.pitch_mrad = round_i32(m.attitude_noise_mrad * rng_.normal());
  const double yaw =
      std::remainder(b.yaw_rad + gyro_bias_[2] / 1000.0 * world_.time_s(), 2 * 3.14159265358979);
  s.yaw_mrad = round_i32(yaw * 1000.0 + m.attitude_noise_mrad * rng_.normal());
  s.attitude_valid = true;
  delivered_ = s;
  return s;
}

}  // namespace ge::hal::sim
