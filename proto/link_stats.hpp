#pragma once
// Receive-side link statistics, kept by the frame decoder and the link handlers on either
// end. Counters wrap (uint32); the Status message carries them saturated to 16 bits.

#include <cstdint>

namespace ge::proto {

struct LinkStats {
  std::uint32_t frames_ok = 0;          // passed framing, CRC, version, type and length
  std::uint32_t crc_errors = 0;         // CRC-16 mismatch
  std::uint32_t cobs_errors = 0;        // stuffing broken (cut frame, garbage)
  std::uint32_t oversized_frames = 0;   // no delimiter within the largest legal frame
  std::uint32_t wrong_version = 0;      // header version we do not speak
  std::uint32_t unknown_type = 0;       // type byte not in the message table
  std::uint32_t bad_length = 0;         // shorter than a header+CRC, or payload size != type's
  std::uint32_t sequence_gaps = 0;      // frame sequence jumped (frames lost in between)
  std::uint32_t rejected_commands = 0;  // well-formed but refused (limits, stale seq, state)
  std::uint32_t rx_overruns = 0;        // bytes lost below the codec (UART overrun)
  std::uint32_t tx_dropped = 0;         // frames not sent because the transmitter was full
  std::uint32_t heartbeat_timeouts = 0;

  [[nodiscard]] constexpr std::uint32_t frame_errors() const noexcept {
    return crc_errors + cobs_errors + oversized_frames + wrong_version + unknown_type + bad_length;
  }
};

[[nodiscard]] constexpr std::uint16_t saturate_u16(std::uint32_t v) noexcept {
  return v > 0xFFFFu ? std::uint16_t{0xFFFF} : static_cast<std::uint16_t>(v);
}

}  // namespace ge::proto
