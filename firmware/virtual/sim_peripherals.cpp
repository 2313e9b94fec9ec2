#include "firmware/virtual/sim_peripherals.hpp"

namespace ge::firmware::sim {

void SimRangers::pulse(std::uint8_t ch) noexcept {
  ++triggers_[ch];
  const std::uint32_t t = clock_.now_us();
  last_trigger_us_[ch] = t;
  if (dead_[ch]) return;
  const std::uint32_t width = distance_mm_[ch] == 0
                                  ? kNoEchoWidthUs
                                  : static_cast<std::uint32_t>(distance_mm_[ch] * 2000u / 343u);
  Pending& p = pending_[ch];
  p.head = 0;
  p.size = 2;
  p.edges[0] = {t + kRiseDelayUs, true};
  p.edges[1] = {t + kRiseDelayUs + width, false};
}

bool SimRangers::pop_edge(std::uint8_t ch, CaptureEdge& out) noexcept {
  Pending& p = pending_[ch];
  if (p.size == 0) return false;
  const CaptureEdge& e = p.edges[p.head];
  if (elapsed_us(clock_.now_us(), e.stamp_us) < 0) return false;  // not happened yet
  out = e;
  ++p.head;
  --p.size;
  return true;
}

bool SimMpu6050::write(std::uint8_t address, std::span<const std::uint8_t> bytes) noexcept {
  if (!present_ || address != mpu6050::kDefaultAddress || bytes.empty()) return false;
  for (std::size_t i = 1; i < bytes.size(); ++i)
    regs_[(bytes[0] + i - 1) & 0x7Fu] = bytes[i];  // auto-increment, like the part
  return true;
}

bool SimMpu6050::write_read(std::uint8_t address, std::span<const std::uint8_t> tx,
                            std::span<std::uint8_t> rx) noexcept {
  if (!present_ || address != mpu6050::kDefaultAddress || tx.size() != 1) return false;
  if (fail_reads_ > 0) {
    --fail_reads_;
    return false;
  }
  for (std::size_t i = 0; i < rx.size(); ++i) rx[i] = regs_[(tx[0] + i) & 0x7Fu];
  return true;
}

void SimMpu6050::put_be(std::uint8_t reg, std::int16_t v) noexcept {
  const auto u = static_cast<std::uint16_t>(v);
  regs_[reg] = static_cast<std::uint8_t>(u >> 8);
  regs_[reg + 1] = static_cast<std::uint8_t>(u & 0xFFu);
}

void SimMpu6050::set_raw_accel(std::int16_t x, std::int16_t y, std::int16_t z) noexcept {
  put_be(mpu6050::kRegAccelXoutH, x);
  put_be(mpu6050::kRegAccelXoutH + 2, y);
  put_be(mpu6050::kRegAccelXoutH + 4, z);
}

void SimMpu6050::set_state(double roll, double pitch, double gx, double gy, double gz,
                           double ax_mm_s2, double ay_mm_s2) noexcept {
  const int afs = (regs_[mpu6050::kRegAccelConfig] >> 3) & 3;
  const int fs = (regs_[mpu6050::kRegGyroConfig] >> 3) & 3;
  const double lsb_per_g = 16384.0 / (1 << afs);
  const double lsb_per_rad_s = 131.0 * 180.0 / 3.14159265358979323846 / (1 << fs);
  // Gravity in the body frame for roll about x, then pitch about y (the filter's convention).
  constexpr double kGravityMmS2 = 9806.65;
  const double ax = -std::sin(pitch) + ax_mm_s2 / kGravityMmS2;
  const double ay = std::sin(roll) * std::cos(pitch) + ay_mm_s2 / kGravityMmS2;
  const double az = std::cos(roll) * std::cos(pitch);
  const auto q = [](double v) {
    const double r = std::round(v);
    return static_cast<std::int16_t>(r > 32767 ? 32767 : (r < -32768 ? -32768 : r));
  };
  set_raw_accel(q(ax * lsb_per_g), q(ay * lsb_per_g), q(az * lsb_per_g));
  put_be(0x41, q((25.0 - 36.53) * 340.0));  // 25 degC
  put_be(mpu6050::kRegAccelXoutH + 8, q(gx * lsb_per_rad_s));
  put_be(mpu6050::kRegAccelXoutH + 10, q(gy * lsb_per_rad_s));
  put_be(mpu6050::kRegAccelXoutH + 12, q(gz * lsb_per_rad_s));
}

void SimDrive::set_duty(Side side, std::int16_t duty_q15) noexcept {
  duty_[idx(side)] = duty_q15;
}

std::uint16_t SimDrive::count(Side side) const noexcept {
  const auto c = static_cast<std::int64_t>(std::floor(position_counts_[idx(side)]));
  return static_cast<std::uint16_t>(static_cast<std::uint64_t>(c) & 0xFFFFu);
}

void SimDrive::step(double dt_s) noexcept {
  for (std::size_t s = 0; s < 2; ++s) {
    const double drive = p_.v_max_mm_s * duty_[s] / 32767.0;
    speed_[s] += (drive - speed_[s]) * dt_s / p_.tau_s;
    if (blocked_[s]) speed_[s] = 0.0;
    position_counts_[s] += speed_[s] * dt_s / p_.mm_per_count;
  }
}

std::size_t SimByteLink::read(std::span<std::uint8_t> buf) noexcept {
  std::size_t n = 0;
  while (n < buf.size() && rx_size_ > 0) {
    buf[n++] = rx_[rx_head_];
    rx_head_ = (rx_head_ + 1) % kCapacity;
    --rx_size_;
  }
  return n;
}

std::size_t SimByteLink::write(std::span<const std::uint8_t> bytes) noexcept {
  std::size_t n = 0;
  while (n < bytes.size() && tx_size_ < tx_limit_) tx_[tx_size_++] = bytes[n++];
  return n;
}

bool SimByteLink::push_rx(std::span<const std::uint8_t> bytes) noexcept {
  if (bytes.size() > kCapacity - rx_size_) return false;
  for (const std::uint8_t b : bytes) {
    rx_[(rx_head_ + rx_size_) % kCapacity] = b;
    ++rx_size_;
  }
  return true;
}

std::size_t SimByteLink::take_tx(std::span<std::uint8_t> out) noexcept {
  const std::size_t n = out.size() < tx_size_ ? out.size() : tx_size_;
  for (std::size_t i = 0; i < n; ++i) out[i] = tx_[i];
  for (std::size_t i = n; i < tx_size_; ++i) tx_[i - n] = tx_[i];
  tx_size_ -= n;
  return n;
}

}  // namespace ge::firmware::sim
