#include "firmware/core/can_link.hpp"

namespace ge::firmware {

bool CanMessageBridge::node_wrote(std::span<const std::uint8_t> bytes,
                                  CanFramePort& port) noexcept {
  bool all_sent = true;
  while (!bytes.empty()) {
    proto::Frame f;
    const auto step = tx_tap_.feed(bytes, f);
    bytes = bytes.subspan(step.consumed);
    if (!step.frame_ended || step.error != proto::FrameError::kNone) continue;
    std::array<proto::CanPayloadFrame, proto::kMaxCanFramesPerMessage> frames{};
    const std::size_t k = proto::to_can_frames(f.type, f.payload_view(), frames);
    for (std::size_t j = 0; j < k; ++j) {
      if (!port.send(frames[j])) {
        ++tx_failures_;
        all_sent = false;
        break;
      }
    }
  }
  return all_sent;
}

std::size_t CanMessageBridge::read_into(std::span<std::uint8_t> buf, CanFramePort& port) noexcept {
  std::size_t n = 0;
  while (n < buf.size()) {
    if (pending_pos_ == pending_size_) {
      pending_size_ = pending_pos_ = 0;
      proto::CanPayloadFrame cf;
      proto::Frame f;
      bool got = false;
      while (!got && port.receive(cf)) {
        if (cf.dlc > 8) continue;  // extended or remote: not the node's table
        got = rx_can_.push(cf.id, cf.dlc, cf.data, f);
      }
      if (!got) break;
      // CAN has no seq byte: number the re-encoded frames so that the node's gap
      // counter stays quiet on a CAN-only link.
      pending_size_ = proto::encode_frame(f.type, rx_seq_++, f.payload_view(), pending_);
    }
    while (n < buf.size() && pending_pos_ < pending_size_) buf[n++] = pending_[pending_pos_++];
  }
  return n;
}

}  // namespace ge::firmware
