// libFuzzer target for the bytes that come from outside: the streaming frame decoder and
// the CAN reassembler. Checks invariants, not just "no crash": every delivered frame is a
// known type of the right size, re-encodes to a frame that parses back identically, and
// the statistics account for every frame that ended.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "proto/can_mapping.hpp"
#include "proto/frame.hpp"

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ge::proto;
  if (size == 0) return 0;
  // The first byte picks the fragment size, so the fuzzer explores fragmentation too.
  const std::size_t chunk = (data[0] % 17) + 1;
  FrameDecoder d;
  std::size_t ended = 0;
  std::size_t delivered = 0;
  for (std::size_t pos = 1; pos < size; pos += chunk) {
    const std::size_t n = size - pos < chunk ? size - pos : chunk;
    std::span<const std::uint8_t> in(data + pos, n);
    while (!in.empty()) {
      Frame f;
      const auto step = d.feed(in, f);
      check(step.consumed > 0 && step.consumed <= in.size());
      in = in.subspan(step.consumed);
      if (!step.frame_ended) continue;
      ++ended;
      if (step.error != FrameError::kNone) continue;
      ++delivered;
      const MessageInfo* info = find_message(static_cast<std::uint8_t>(f.type));
      check(info != nullptr && info->payload_size == f.payload_size);
      std::array<std::uint8_t, kMaxWireFrameSize> wire{};
      const std::size_t w = encode_frame(f.type, f.seq, f.payload_view(), wire, f.version);
      check(w >= 2 && wire[0] == 0 && wire[w - 1] == 0);
      Frame g;
      check(parse_frame(std::span<const std::uint8_t>(wire).subspan(1, w - 2), g) ==
            FrameError::kNone);
      check(g.type == f.type && g.seq == f.seq && g.payload_size == f.payload_size);
      for (std::size_t i = 0; i < f.payload_size; ++i) check(g.payload[i] == f.payload[i]);
    }
  }
  check(d.stats().frames_ok == delivered);
  check(d.stats().frames_ok + d.stats().frame_errors() == ended);

  // The same bytes as CAN traffic: 11 bytes per frame (id, dlc, 8 data).
  CanReassembler r;
  for (std::size_t pos = 1; pos + 11 <= size; pos += 11) {
    const auto id = static_cast<std::uint16_t>(((data[pos] << 8) | data[pos + 1]) & 0x7FF);
    Frame f;
    if (r.push(id, static_cast<std::uint8_t>(data[pos + 2] % 9),
               std::span<const std::uint8_t>(data + pos + 3, 8), f)) {
      const MessageInfo* info = find_message(static_cast<std::uint8_t>(f.type));
      check(info != nullptr && info->payload_size == f.payload_size);
    }
  }
  return 0;
}
