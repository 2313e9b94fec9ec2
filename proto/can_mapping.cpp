#include "proto/can_mapping.hpp"

namespace ge::proto {

std::size_t to_can_frames(MessageType type, std::span<const std::uint8_t> payload,
                          std::span<CanPayloadFrame> out) noexcept {
  const MessageInfo* info = find_message(static_cast<std::uint8_t>(type));
  if (info == nullptr || payload.size() != info->payload_size || out.size() < info->can_frames)
    return 0;
  for (std::size_t k = 0; k < info->can_frames; ++k) {
    const std::size_t begin = 8 * k;
    const std::size_t n = payload.size() - begin < 8 ? payload.size() - begin : 8;
    out[k].id = static_cast<std::uint16_t>(info->can_base_id + k);
    out[k].dlc = static_cast<std::uint8_t>(n);
    out[k].data = {};
    for (std::size_t i = 0; i < n; ++i) out[k].data[i] = payload[begin + i];
  }
  return info->can_frames;
}

bool CanReassembler::push(std::uint16_t id, std::uint8_t dlc, std::span<const std::uint8_t> data,
                          Frame& out) noexcept {
  for (std::size_t t = 0; t < kMessageTable.size(); ++t) {
    const MessageInfo& info = kMessageTable[t];
    if (id < info.can_base_id || id >= info.can_base_id + info.can_frames) continue;
    const auto k = static_cast<std::uint8_t>(id - info.can_base_id);
    const std::size_t begin = 8u * k;
    const std::size_t want = info.payload_size - begin < 8 ? info.payload_size - begin : 8;
    Partial& p = partial_[t];
    if (dlc != want || data.size() < want) {
      ++stats_.bad_dlc;
      p.next_frame = 0;
      return false;
    }
    if (k != p.next_frame) {
      // A lost frame: the bytes collected so far belong to an older message. Drop them and
      // restart only on a first frame.
      ++stats_.out_of_order;
      p.next_frame = 0;
      if (k != 0) return false;
    }
    for (std::size_t i = 0; i < want; ++i) p.bytes[begin + i] = data[i];
    p.next_frame = static_cast<std::uint8_t>(k + 1);
    if (p.next_frame < info.can_frames) return false;
    p.next_frame = 0;
    out.version = kProtocolVersion;
    out.type = info.type;
    out.seq = 0;
    out.payload_size = static_cast<std::uint8_t>(info.payload_size);
    for (std::size_t i = 0; i < info.payload_size; ++i) out.payload[i] = p.bytes[i];
    ++stats_.messages_ok;
    return true;
  }
  ++stats_.unknown_id;
  return false;
}

}  // namespace ge::proto
