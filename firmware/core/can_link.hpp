#pragma once
// The node's host link over CAN (proto/can_mapping.hpp), as a ByteLink, so the node logic
// is the same on either bus. The node writes serial frames; each whole frame it writes is
// cut into its CAN frames and sent. CAN messages reassembled from the bus are re-encoded as
// serial frames and read by the node between frames, through the same decoder, checks and
// statistics as serial input.
//
// CanMessageBridge is the conversion alone, for a board that mirrors its UART onto CAN
// (firmware/board/stm32f405 UartCanLink); CanByteLink is a link that is CAN only.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware/core/peripherals.hpp"
#include "proto/can_mapping.hpp"
#include "proto/frame.hpp"

namespace ge::firmware {

// A CAN controller's frame interface: the board's bxCAN driver, or a test's bus.
class CanFramePort {
 public:
  virtual ~CanFramePort() = default;
  // False when no transmit mailbox is free (the frame is not sent).
  [[nodiscard]] virtual bool send(const proto::CanPayloadFrame& f) noexcept = 0;
  // False when nothing was received. A frame that is not an 11-bit data frame has dlc > 8.
  [[nodiscard]] virtual bool receive(proto::CanPayloadFrame& f) noexcept = 0;
};

class CanMessageBridge {
 public:
  // Bytes the node wrote (whole frames or pieces of them): every frame they complete goes
  // out as CAN frames. Returns false when a CAN frame found no mailbox (that message's
  // CAN copy is incomplete; the receiver drops it as out of order).
  bool node_wrote(std::span<const std::uint8_t> bytes, CanFramePort& port) noexcept;
  // Fills buf with serial frame bytes of messages received on CAN. A frame never splits
  // across reads of different messages: the rest of one is delivered before the next.
  [[nodiscard]] std::size_t read_into(std::span<std::uint8_t> buf, CanFramePort& port) noexcept;
  // True while part of a re-encoded frame is still to be read (the reader must take it
  // before bytes from another source, or both frames break).
  [[nodiscard]] bool mid_frame() const noexcept { return pending_pos_ < pending_size_; }
  [[nodiscard]] const proto::CanStats& stats() const noexcept { return rx_can_.stats(); }
  [[nodiscard]] std::uint32_t tx_failures() const noexcept { return tx_failures_; }

 private:
  proto::FrameDecoder tx_tap_{};
  proto::CanReassembler rx_can_{};
  std::array<std::uint8_t, proto::kMaxWireFrameSize> pending_{};
  std::size_t pending_size_ = 0;
  std::size_t pending_pos_ = 0;
  std::uint32_t tx_failures_ = 0;
  std::uint8_t rx_seq_ = 0;
};

class CanByteLink final : public ByteLink {
 public:
  explicit CanByteLink(CanFramePort& port) noexcept : port_(port) {}
  [[nodiscard]] std::size_t read(std::span<std::uint8_t> buf) noexcept override {
    return bridge_.read_into(buf, port_);
  }
  // The frames leave as they are written; mailbox space shows as tx_failures instead.
  [[nodiscard]] std::size_t tx_space() const noexcept override { return proto::kMaxWireFrameSize; }
  std::size_t write(std::span<const std::uint8_t> bytes) noexcept override {
    (void)bridge_.node_wrote(bytes, port_);
    return bytes.size();
  }
  [[nodiscard]] const CanMessageBridge& bridge() const noexcept { return bridge_; }

 private:
  CanFramePort& port_;
  CanMessageBridge bridge_{};
};

}  // namespace ge::firmware
