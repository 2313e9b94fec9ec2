#pragma once
// Golden byte vectors: whole wire frames (delimiters included), computed once by an
// independent implementation (Python, bytewise CRC and textbook COBS) and pasted here.
// golden_check.cpp proves at compile time that this codec reproduces them, in every build
// that compiles ge_proto: host, aarch64/armhf and the arm-none-eabi firmware. The host
// tests (tests/firmware/proto_golden_test.cpp) check them again at run time, and decode
// them back.

#include <array>
#include <cstdint>

#include "proto/frame.hpp"
#include "proto/generated/messages.hpp"

namespace ge::proto::golden {

inline constexpr std::array<std::uint8_t, 9> kCrcCheckInput = {'1', '2', '3', '4', '5',
                                                               '6', '7', '8', '9'};
inline constexpr std::uint16_t kCrcCheckValue = 0x29B1;

// Heartbeat{seq 0x01020304, host_time_ms 1000}, frame seq 5.
inline constexpr Heartbeat kHeartbeat{0x01020304u, 1000u};
inline constexpr std::uint8_t kHeartbeatSeq = 5;
inline constexpr std::array<std::uint8_t, 16> kHeartbeatWire = {
    0x00, 0x0A, 0x01, 0x02, 0x05, 0x04, 0x03, 0x02, 0x01, 0xE8, 0x03, 0x01, 0x03, 0x0B, 0x87, 0x00};

// MotorCommand{seq 7, left 250 mm/s, right -250 mm/s, enable}, frame seq 0.
inline constexpr MotorCommand kMotorCommand{7, 250, -250, kCommandEnable, 0};
inline constexpr std::uint8_t kMotorCommandSeq = 0;
inline constexpr std::array<std::uint8_t, 16> kMotorCommandWire = {
    0x00, 0x03, 0x01, 0x10, 0x02, 0x07, 0x02, 0xFA, 0x04, 0x06, 0xFF, 0x01, 0x03, 0x93, 0xBD, 0x00};

// Hello{version 1, min 1, role host, 0 rangers, build 0xDEADBEEF}, frame seq 0x7F.
inline constexpr Hello kHello{1, 1, 0, 0, 0xDEADBEEFu};
inline constexpr std::uint8_t kHelloSeq = 0x7F;
inline constexpr std::array<std::uint8_t, 16> kHelloWire = {
    0x00, 0x06, 0x01, 0x01, 0x7F, 0x01, 0x01, 0x01, 0x07, 0xEF, 0xBE, 0xAD, 0xDE, 0x5B, 0x55, 0x00};

template <typename M, std::size_t N>
[[nodiscard]] constexpr bool encodes_to(const M& m, std::uint8_t seq,
                                        const std::array<std::uint8_t, N>& wire) noexcept {
  std::array<std::uint8_t, kMaxWireFrameSize> out{};
  if (encode_message(m, seq, out) != N) return false;
  for (std::size_t i = 0; i < N; ++i)
    if (out[i] != wire[i]) return false;
  return true;
}

template <typename M, std::size_t N>
[[nodiscard]] constexpr bool decodes_to(const std::array<std::uint8_t, N>& wire, std::uint8_t seq,
                                        const M& expected) noexcept {
  Frame f{};
  // Strip the two delimiters: parse_frame takes the bytes between them.
  if (parse_frame(std::span<const std::uint8_t>(wire).subspan(1, N - 2), f) != FrameError::kNone)
    return false;
  M m{};
  return f.seq == seq && decode_message(f, m) && m == expected;
}

[[nodiscard]] constexpr bool all_golden_vectors_hold() noexcept {
  return crc16_ccitt_false(kCrcCheckInput) == kCrcCheckValue &&
         encodes_to(kHeartbeat, kHeartbeatSeq, kHeartbeatWire) &&
         encodes_to(kMotorCommand, kMotorCommandSeq, kMotorCommandWire) &&
         encodes_to(kHello, kHelloSeq, kHelloWire) &&
         decodes_to(kHeartbeatWire, kHeartbeatSeq, kHeartbeat) &&
         decodes_to(kMotorCommandWire, kMotorCommandSeq, kMotorCommand) &&
         decodes_to(kHelloWire, kHelloSeq, kHello);
}

}  // namespace ge::proto::golden
