#pragma once
// Consistent Overhead Byte Stuffing (Cheshire & Baker 1999): removes every 0x00 from a
// frame so 0x00 can delimit frames on the byte stream. Overhead: 1 byte per 254, plus 1.
// Pure functions over caller buffers; no state, no allocation.

#include <cstddef>
#include <cstdint>
#include <span>

namespace ge::proto {

[[nodiscard]] constexpr std::size_t cobs_max_encoded_size(std::size_t raw_size) noexcept {
  return raw_size + raw_size / 254 + 1;
}

// Encodes in into out (no delimiter). Returns the encoded length, or 0 when out is too small.
// Decodes one frame (without its delimiter) into out. Returns the decoded length, or -1
// when in holds a 0x00, a code byte points past the end, or out is too small.
[[nodiscard]] constexpr std::size_t cobs_encode(std::span<const std::uint8_t> in,
                                                std::span<std::uint8_t> out) noexcept {
  if (out.size() < cobs_max_encoded_size(in.size())) return 0;
  std::size_t code_at = 0;  // where the current block's code byte goes
  std::size_t o = 1;
  std::uint8_t code = 1;
  for (const std::uint8_t b : in) {
    if (b != 0) {
      out[o++] = b;
      ++code;
    }
    if (b == 0 || code == 0xFF) {
      out[code_at] = code;
      code_at = o++;
      code = 1;
    }
  }
  out[code_at] = code;
  return o;
}

[[nodiscard]] constexpr std::ptrdiff_t cobs_decode(std::span<const std::uint8_t> in,
                                                   std::span<std::uint8_t> out) noexcept {
  std::size_t i = 0;
  std::size_t o = 0;
  while (i < in.size()) {
    const std::uint8_t code = in[i++];
    if (code == 0) return -1;
    const std::size_t run = code - 1u;
    if (i + run > in.size() || o + run > out.size()) return -1;
    for (std::size_t k = 0; k < run; ++k) {
      if (in[i] == 0) return -1;
      out[o++] = in[i++];
    }
    // A block shorter than 254 data bytes stands for "data, then a zero" unless it ends
    // the frame; the zero is implicit.
    if (code != 0xFF && i < in.size()) {
      if (o >= out.size()) return -1;
      out[o++] = 0;
    }
  }
  return static_cast<std::ptrdiff_t>(o);
}

}  // namespace ge::proto
