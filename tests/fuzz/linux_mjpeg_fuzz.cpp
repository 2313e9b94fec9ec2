// Fuzz target: arbitrary bytes into LibjpegMjpegDecoder, twice: as a whole frame, and as
// overwrites (offset, value pairs) of a valid 32 x 16 4:2:2 baseline JPEG, so the bytes also
// reach the marker, Huffman and entropy-decoding paths behind a valid header. The decoder
// must never crash and answer only ok, kBadData or kExhausted.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "hal/linux/libjpeg_mjpeg_decoder.hpp"
#include "tests/linux/jpeg_test_codec.hpp"

namespace {

constexpr std::uint32_t kW = 32;
constexpr std::uint32_t kH = 16;

void check(ge::core::Status s) {
  if (s.ok()) return;
  const ge::core::ErrorCode c = s.error().code;
  if (c != ge::core::ErrorCode::kBadData && c != ge::core::ErrorCode::kExhausted) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static ge::hal::linux_hal::LibjpegMjpegDecoder decoder;
  static const bool prepared = decoder.prepare(kW, kH).ok();
  static const std::vector<std::uint8_t> seed =
      ge::test::encode_yuyv_jpeg(ge::test::test_yuyv(kW, kH), kW, kH, {75, 2, 1});
  if (!prepared) std::abort();
  static std::vector<std::uint8_t> out(kW * kH * 2);
  check(decoder.decode({data, size}, out));
  std::vector<std::uint8_t> frame = seed;
  for (std::size_t i = 0; i + 1 < size; i += 2) {
    // Offsets weighted towards the headers (the first ~600 bytes) and the entropy data.
    frame[(std::size_t{data[i]} * 3 + i) % frame.size()] = data[i + 1];
  }
  if (size % 5 == 1) frame.resize(frame.size() * (size % 7) / 7);  // truncations too
  check(decoder.decode(frame, out));
  return 0;
}
