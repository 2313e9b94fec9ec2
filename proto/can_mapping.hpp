#pragma once
// CAN mapping: message M travels as ceil(M::kPayloadSize / 8) classic CAN frames with
// 11-bit IDs can_base_id + k, frame k carrying payload bytes [8k, 8k+8) (table and layout:
// README.md, groundeye.dbc). Frames of one message are sent in order; CAN's own CRC and
// retransmission replace the serial CRC and sequence byte. No I/O here: the board's bxCAN
// driver and hal::CanBus users move the frames.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "proto/frame.hpp"

namespace ge::proto {

struct CanPayloadFrame {
  std::uint16_t id = 0;
  std::uint8_t dlc = 0;
  std::array<std::uint8_t, 8> data{};
};

inline constexpr std::size_t kMaxCanFramesPerMessage = (kMaxPayloadSize + 7) / 8;

// Splits a payload of type `type` into frames. Returns how many were written, 0 when the
// payload size is not the type's or out is too short.
[[nodiscard]] std::size_t to_can_frames(MessageType type, std::span<const std::uint8_t> payload,
                                        std::span<CanPayloadFrame> out) noexcept;

template <typename M>
[[nodiscard]] std::size_t message_to_can(const M& m, std::span<CanPayloadFrame> out) noexcept {
  std::array<std::uint8_t, M::kPayloadSize> payload{};
  encode(m, std::span<std::uint8_t, M::kPayloadSize>(payload));
  return to_can_frames(M::kType, payload, out);
}

struct CanStats {
  std::uint32_t messages_ok = 0;
  std::uint32_t unknown_id = 0;    // not in the table (another node's traffic: ignored)
  std::uint32_t bad_dlc = 0;       // DLC not what the table says for that frame
  std::uint32_t out_of_order = 0;  // frame k without frames 0..k-1 just before it
};

// Reassembles messages from frames; one partial message per type, so interleaved types
// from the same node are fine. push() returns true when out holds a complete message
// (version kProtocolVersion, seq 0).
class CanReassembler {
 public:
  [[nodiscard]] bool push(std::uint16_t id, std::uint8_t dlc, std::span<const std::uint8_t> data,
                          Frame& out) noexcept;
  [[nodiscard]] const CanStats& stats() const noexcept { return stats_; }

 private:
  struct Partial {
    std::uint8_t next_frame = 0;
    std::array<std::uint8_t, kMaxPayloadSize> bytes{};
  };
  std::array<Partial, kMessageTable.size()> partial_{};
  CanStats stats_{};
};

}  // namespace ge::proto
