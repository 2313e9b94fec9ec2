#pragma once
// Serial framing: [0x00] COBS( version | type | seq | payload | CRC-16 big-endian ) [0x00].
//
// The CRC (CRC-16/CCITT-FALSE, crc16.hpp) covers version..payload. A frame starts *and* ends
// with a delimiter, so a frame cut short by a reset or a dropped byte only costs itself:
// the next frame's leading 0x00 closes the broken one. Payload length is implied by the
// type (fixed layouts, generated/messages.hpp) and checked.
//
// parse_frame() is the pure parser of one delimited frame (PX4 habit: a pure function in
// its own file, unit-tested with fragmented and broken input); FrameDecoder is the
// streaming front end fed arbitrary fragments.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "proto/cobs.hpp"
#include "proto/crc16.hpp"
#include "proto/enums.hpp"
#include "proto/generated/messages.hpp"
#include "proto/link_stats.hpp"

namespace ge::proto {

inline constexpr std::uint8_t kFrameDelimiter = 0x00;
inline constexpr std::size_t kFrameHeaderSize = 3;  // version, type, seq
inline constexpr std::size_t kFrameCrcSize = 2;
inline constexpr std::size_t kMaxRawFrameSize = kFrameHeaderSize + kMaxPayloadSize + kFrameCrcSize;
inline constexpr std::size_t kMaxCobsFrameSize = cobs_max_encoded_size(kMaxRawFrameSize);
// What encode_frame() writes at most: both delimiters included. Size transmit buffers so.
inline constexpr std::size_t kMaxWireFrameSize = kMaxCobsFrameSize + 2;

struct Frame {
  std::uint8_t version = 0;
  MessageType type{};
  std::uint8_t seq = 0;
  std::uint8_t payload_size = 0;
  std::array<std::uint8_t, kMaxPayloadSize> payload{};

  [[nodiscard]] constexpr std::span<const std::uint8_t> payload_view() const noexcept {
    return std::span<const std::uint8_t>(payload).first(payload_size);
  }
};

enum class FrameError : std::uint8_t {
  kNone,
  kCobs,
  kCrc,
  kWrongVersion,
  kUnknownType,
  kBadLength,
  kOversized,
};

[[nodiscard]] const char* to_string(FrameError e) noexcept;

// Index into kMessageTable, or kMessageTable.size() when the type is unknown. An index
// rather than a pointer: GCC's -fsanitize=undefined instruments pointer compares in a way
// that is not a constant expression, and parse_frame must stay constexpr for the
// compile-time golden check.
[[nodiscard]] constexpr std::size_t find_message_index(std::uint8_t type) noexcept {
  for (std::size_t i = 0; i < kMessageTable.size(); ++i)
    if (static_cast<std::uint8_t>(kMessageTable[i].type) == type) return i;
  return kMessageTable.size();
}

[[nodiscard]] inline const MessageInfo* find_message(std::uint8_t type) noexcept {
  const std::size_t i = find_message_index(type);
  return i < kMessageTable.size() ? &kMessageTable[i] : nullptr;
}

// Parses one frame's COBS bytes (between delimiters, delimiters excluded). Checks, in this
// order: stuffing, minimum length, CRC, version (Hello is accepted at any version, since
// it is how two sides learn each other's), type, payload length.
[[nodiscard]] constexpr FrameError parse_frame(std::span<const std::uint8_t> cobs_bytes,
                                               Frame& out) noexcept {
  if (cobs_bytes.size() > kMaxCobsFrameSize) return FrameError::kOversized;
  std::array<std::uint8_t, kMaxRawFrameSize> raw{};
  const std::ptrdiff_t n = cobs_decode(cobs_bytes, raw);
  if (n < 0) return FrameError::kCobs;
  const auto size = static_cast<std::size_t>(n);
  if (size < kFrameHeaderSize + kFrameCrcSize) return FrameError::kBadLength;
  const std::span<const std::uint8_t> body(raw.data(), size - kFrameCrcSize);
  const auto crc_rx = static_cast<std::uint16_t>((raw[size - 2] << 8) | raw[size - 1]);
  if (crc16_ccitt_false(body) != crc_rx) return FrameError::kCrc;
  const std::uint8_t version = raw[0];
  const std::uint8_t type = raw[1];
  if (version != kProtocolVersion && type != static_cast<std::uint8_t>(MessageType::kHello))
    return FrameError::kWrongVersion;
  const std::size_t index = find_message_index(type);
  if (index == kMessageTable.size()) return FrameError::kUnknownType;
  const std::size_t payload_size = body.size() - kFrameHeaderSize;
  if (payload_size != kMessageTable[index].payload_size) return FrameError::kBadLength;
  out.version = version;
  out.type = kMessageTable[index].type;
  out.seq = raw[2];
  out.payload_size = static_cast<std::uint8_t>(payload_size);
  for (std::size_t i = 0; i < payload_size; ++i) out.payload[i] = body[kFrameHeaderSize + i];
  return FrameError::kNone;
}

// Writes the wire form of one frame into out. Returns bytes written, 0 when out is too
// small or the payload is larger than kMaxPayloadSize.
[[nodiscard]] constexpr std::size_t encode_frame(MessageType type, std::uint8_t seq,
                                                 std::span<const std::uint8_t> payload,
                                                 std::span<std::uint8_t> out,
                                                 std::uint8_t version = kProtocolVersion) noexcept {
  if (payload.size() > kMaxPayloadSize) return 0;
  std::array<std::uint8_t, kMaxRawFrameSize> raw{};
  raw[0] = version;
  raw[1] = static_cast<std::uint8_t>(type);
  raw[2] = seq;
  for (std::size_t i = 0; i < payload.size(); ++i) raw[kFrameHeaderSize + i] = payload[i];
  const std::size_t body = kFrameHeaderSize + payload.size();
  const std::uint16_t crc = crc16_ccitt_false(std::span<const std::uint8_t>(raw.data(), body));
  raw[body] = static_cast<std::uint8_t>(crc >> 8);
  raw[body + 1] = static_cast<std::uint8_t>(crc & 0xFFu);
  const std::size_t raw_size = body + kFrameCrcSize;
  if (out.size() < cobs_max_encoded_size(raw_size) + 2) return 0;
  out[0] = kFrameDelimiter;
  const std::size_t n =
      cobs_encode(std::span<const std::uint8_t>(raw.data(), raw_size), out.subspan(1));
  out[1 + n] = kFrameDelimiter;
  return n + 2;
}

template <typename M>
[[nodiscard]] constexpr std::size_t encode_message(const M& m, std::uint8_t seq,
                                                   std::span<std::uint8_t> out) noexcept {
  std::array<std::uint8_t, M::kPayloadSize> payload{};
  encode(m, std::span<std::uint8_t, M::kPayloadSize>(payload));
  return encode_frame(M::kType, seq, payload, out);
}

// True and m filled when f is a valid frame of M's type.
template <typename M>
[[nodiscard]] constexpr bool decode_message(const Frame& f, M& m) noexcept {
  if (f.type != M::kType || f.payload_size != M::kPayloadSize) return false;
  decode(std::span<const std::uint8_t, M::kPayloadSize>(f.payload.data(), M::kPayloadSize), m);
  return true;
}

// Streaming decoder: feed() it whatever the transport delivered, in any fragmentation.
// It resynchronises on the next delimiter after any error and counts every error in
// stats(). No heap: one kMaxCobsFrameSize buffer inside.
class FrameDecoder {
 public:
  struct Step {
    std::size_t consumed = 0;              // bytes of the input used by this step
    bool frame_ended = false;              // a delimiter closed a non-empty frame in this step
    FrameError error = FrameError::kNone;  // for that frame; kNone and frame_ended: out valid
  };

  // Consumes input up to and including the first delimiter that closes a non-empty frame
  // (or all of it). Call again with the rest until it is empty.
  [[nodiscard]] Step feed(std::span<const std::uint8_t> in, Frame& out) noexcept;

  // Drops a partial frame (e.g. after the transport reported an overrun).
  void reset() noexcept {
    size_ = 0;
    overflow_ = false;
  }

  [[nodiscard]] const LinkStats& stats() const noexcept { return stats_; }
  [[nodiscard]] LinkStats& stats() noexcept { return stats_; }

 private:
  void count(FrameError e) noexcept;
  void track_sequence(std::uint8_t seq) noexcept;

  std::array<std::uint8_t, kMaxCobsFrameSize> buf_{};
  std::size_t size_ = 0;
  bool overflow_ = false;
  bool have_seq_ = false;
  std::uint8_t next_seq_ = 0;
  LinkStats stats_{};
};

}  // namespace ge::proto
