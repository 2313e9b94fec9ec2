#include "hal/linux/witmotion_parser.hpp"

#include <cmath>
#include <numbers>

namespace ge::hal::witmotion {

namespace {
std::uint8_t checksum(const std::uint8_t* b) noexcept {
  unsigned sum = 0;
  for (std::size_t i = 0; i < kPacketBytes - 1; ++i) sum += b[i];
  return static_cast<std::uint8_t>(sum & 0xFF);
}
}  // namespace

std::optional<Packet> Parser::push(std::uint8_t byte) noexcept {
  if (size_ == 0 && byte != kHeader) {
    ++counters_.skipped_bytes;
    return std::nullopt;
  }
  buf_[size_++] = byte;
  if (size_ < kPacketBytes) return std::nullopt;
  size_ = 0;
  if (checksum(buf_.data()) != buf_[kPacketBytes - 1]) {
    ++counters_.checksum_errors;
    // Resynchronise: the packet may have started at a later 0x55 inside this one.
    for (std::size_t i = 1; i < kPacketBytes; ++i) {
      if (buf_[i] == kHeader) {
        std::size_t n = 0;
        for (std::size_t j = i; j < kPacketBytes; ++j) buf_[n++] = buf_[j];
        size_ = n;
        counters_.skipped_bytes += i;
        return std::nullopt;
      }
    }
    counters_.skipped_bytes += kPacketBytes;
    return std::nullopt;
  }
  Packet p;
  p.type = buf_[1];
  for (std::size_t i = 0; i < 4; ++i) {
    p.words[i] = static_cast<std::int16_t>(buf_[2 + 2 * i] | (buf_[3 + 2 * i] << 8));
  }
  ++counters_.packets;
  return p;
}

std::array<std::uint8_t, kPacketBytes> encode(const Packet& p) noexcept {
  std::array<std::uint8_t, kPacketBytes> b{};
  b[0] = kHeader;
  b[1] = p.type;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto w = static_cast<std::uint16_t>(p.words[i]);
    b[2 + 2 * i] = static_cast<std::uint8_t>(w & 0xFF);
    b[3 + 2 * i] = static_cast<std::uint8_t>(w >> 8);
  }
  b[10] = checksum(b.data());
  return b;
}

std::int32_t accel_mm_s2(std::int16_t raw) noexcept {
  constexpr double kG_mm_s2 = 9806.65;
  return static_cast<std::int32_t>(std::lround(raw / 32768.0 * 16.0 * kG_mm_s2));
}

std::int32_t gyro_mrad_s(std::int16_t raw) noexcept {
  return static_cast<std::int32_t>(
      std::lround(raw / 32768.0 * 2000.0 * std::numbers::pi / 180.0 * 1000.0));
}

std::int32_t angle_mrad(std::int16_t raw) noexcept {
  return static_cast<std::int32_t>(std::lround(raw / 32768.0 * std::numbers::pi * 1000.0));
}

}  // namespace ge::hal::witmotion
