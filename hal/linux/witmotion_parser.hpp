#pragma once
// WitMotion serial IMU protocol (WT901, JY901, HWT905...): pure parser, no I/O.
//
// 11-byte packets: 0x55, type, 8 data bytes (four little-endian int16), checksum = low byte
// of the sum of the first 10 bytes. Types: 0x51 acceleration (16 g full scale), 0x52
// angular rate (2000 deg/s), 0x53 angle (180 deg); the fourth word is temperature
// (0.01 C) on 0x51/0x52 and the firmware version on 0x53. Other types (time, magnetometer,
// quaternion...) are checked and skipped. Bytes arrive in any fragmentation; after a bad
// checksum the parser resynchronises on the next 0x55.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace ge::hal::witmotion {

inline constexpr std::uint8_t kHeader = 0x55;
inline constexpr std::uint8_t kTypeAccel = 0x51;
inline constexpr std::uint8_t kTypeGyro = 0x52;
inline constexpr std::uint8_t kTypeAngle = 0x53;
inline constexpr std::size_t kPacketBytes = 11;

struct Packet {
  std::uint8_t type = 0;
  std::array<std::int16_t, 4> words{};
  bool operator==(const Packet&) const = default;
};

struct ParserCounters {
  std::uint64_t packets = 0;
  std::uint64_t checksum_errors = 0;
  std::uint64_t skipped_bytes = 0;  // bytes dropped while looking for a header
};

class Parser {
 public:
  // One byte in; a packet out when this byte completed one with a good checksum.
  [[nodiscard]] std::optional<Packet> push(std::uint8_t byte) noexcept;
  void reset() noexcept { size_ = 0; }
  [[nodiscard]] const ParserCounters& counters() const noexcept { return counters_; }

 private:
  std::array<std::uint8_t, kPacketBytes> buf_{};
  std::size_t size_ = 0;
  ParserCounters counters_;
};

[[nodiscard]] std::array<std::uint8_t, kPacketBytes> encode(const Packet& p) noexcept;

// Unit conversions of the packet words (robot frame when the module is mounted x forward,
// y left, z up, as hal/imu.hpp).
[[nodiscard]] std::int32_t accel_mm_s2(std::int16_t raw) noexcept;  // 16 g / 32768
[[nodiscard]] std::int32_t gyro_mrad_s(std::int16_t raw) noexcept;  // 2000 deg/s / 32768
[[nodiscard]] std::int32_t angle_mrad(std::int16_t raw) noexcept;   // 180 deg / 32768

}  // namespace ge::hal::witmotion
