#pragma once
// CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, not reflected, xorout 0; check value 0x29B1
// for "123456789". A nibble table (32 bytes of flash) rather than a 512-byte byte table:
// the MCU checks at most a few kB/s, and flash is the budget that is tight.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace ge::proto {

inline constexpr std::uint16_t kCrc16Init = 0xFFFF;

namespace detail {
inline constexpr std::array<std::uint16_t, 16> kCrc16Nibble = [] {
  std::array<std::uint16_t, 16> t{};
  for (std::uint16_t n = 0; n < 16; ++n) {
    auto c = static_cast<std::uint16_t>(n << 12);
    for (int b = 0; b < 4; ++b)
      c = static_cast<std::uint16_t>((c & 0x8000u) ? ((c << 1) ^ 0x1021u) : (c << 1));
    t[n] = c;
  }
  return t;
}();
}  // namespace detail

[[nodiscard]] constexpr std::uint16_t crc16_update(std::uint16_t crc,
                                                   std::span<const std::uint8_t> data) noexcept {
  for (const std::uint8_t byte : data) {
    crc = static_cast<std::uint16_t>((crc << 4) ^ detail::kCrc16Nibble[(crc >> 12) ^ (byte >> 4)]);
    crc =
        static_cast<std::uint16_t>((crc << 4) ^ detail::kCrc16Nibble[(crc >> 12) ^ (byte & 0x0Fu)]);
  }
  return crc;
}

[[nodiscard]] constexpr std::uint16_t crc16_ccitt_false(
    std::span<const std::uint8_t> data) noexcept {
  return crc16_update(kCrc16Init, data);
}

}  // namespace ge::proto
