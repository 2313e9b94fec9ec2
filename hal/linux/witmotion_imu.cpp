#include "hal/linux/witmotion_imu.hpp"

namespace ge::hal::linux_hal {

namespace {
using core::ErrorCode;
using core::make_error;
constexpr int kMaxReadsPerCall = 16;  // bounds read(): 4 KiB is ~40 ms of 921600 baud
}  // namespace

void WitmotionImu::apply(const witmotion::Packet& p) noexcept {
  namespace w = ge::hal::witmotion;
  switch (p.type) {
    case w::kTypeAccel:
      for (std::size_t i = 0; i < 3; ++i) sample_.accel_mm_s2[i] = w::accel_mm_s2(p.words[i]);
      have_accel_ = true;
      break;
    case w::kTypeGyro:
      for (std::size_t i = 0; i < 3; ++i) sample_.gyro_mrad_s[i] = w::gyro_mrad_s(p.words[i]);
      have_gyro_ = true;
      break;
    case w::kTypeAngle:
      sample_.roll_mrad = w::angle_mrad(p.words[0]);
      sample_.pitch_mrad = w::angle_mrad(p.words[1]);
      sample_.yaw_mrad = w::angle_mrad(p.words[2]);
      sample_.attitude_valid = true;
      break;
    default: return;
  }
  if (have_accel_ && have_gyro_) {
    sample_.stamp_ns = clock_.now_ns();
    fresh_ = true;
  }
}

core::Result<ImuSample> WitmotionImu::read() noexcept {
  const std::uint64_t bad_before = parser_.counters().checksum_errors;
  const std::uint64_t good_before = parser_.counters().packets;
  for (int n = 0; n < kMaxReadsPerCall; ++n) {
    core::Result<std::size_t> r = port_.read(buf_, 0);
    if (!r.ok()) {
      if (r.error().code == ErrorCode::kWouldBlock) break;
      parser_.reset();  // a reconnected port starts mid-packet
      return r.error();
    }
    for (std::size_t i = 0; i < *r; ++i) {
      if (const auto p = parser_.push(buf_[i])) apply(*p);
    }
  }
  if (fresh_) {
    fresh_ = false;
    return sample_;
  }
  if (parser_.counters().checksum_errors != bad_before &&
      parser_.counters().packets == good_before) {
    return make_error(ErrorCode::kBadData,
                      "WitMotion IMU: packets failed their checksum (baud? noise?)");
  }
  return make_error(ErrorCode::kWouldBlock, "WitMotion IMU: no new sample");
}

}  // namespace ge::hal::linux_hal
