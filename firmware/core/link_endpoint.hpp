#pragma once
// The MCU's end of the host link: bytes from a ByteLink through the shared frame decoder
// into whole messages, and messages out as whole frames (never a partial frame: a frame
// that does not fit the transmitter is dropped and counted, so the stream stays parseable).

#include <array>
#include <cstdint>

#include "firmware/core/peripherals.hpp"
#include "proto/frame.hpp"

namespace ge::firmware {

class LinkEndpoint {
 public:
  explicit LinkEndpoint(ByteLink& link) noexcept : link_(link) {}

  // Reads what the link has and calls on_frame(const proto::Frame&) for each valid frame.
  // Bounded work per call (kMaxBytesPerPoll) so a flood cannot starve the control loop.
  template <typename OnFrame>
  void poll(OnFrame&& on_frame) noexcept {
    stats().rx_overruns += link_.take_overruns();
    std::array<std::uint8_t, 64> buf{};
    std::size_t budget = kMaxBytesPerPoll;
    while (budget > 0) {
      const std::size_t n =
          link_.read(std::span<std::uint8_t>(buf).first(budget < buf.size() ? budget : buf.size()));
      if (n == 0) break;
      budget -= n;
      std::span<const std::uint8_t> in(buf.data(), n);
      while (!in.empty()) {
        const auto step = decoder_.feed(in, frame_);
        in = in.subspan(step.consumed);
        if (step.frame_ended && step.error == proto::FrameError::kNone) on_frame(frame_);
      }
    }
  }

  template <typename M>
  bool send(const M& m) noexcept {
    std::array<std::uint8_t, proto::kMaxWireFrameSize> wire{};
    const std::size_t n = proto::encode_message(m, tx_seq_, wire);
    if (n == 0 || link_.tx_space() < n) {
      ++stats().tx_dropped;
      return false;
    }
    ++tx_seq_;
    return link_.write(std::span<const std::uint8_t>(wire.data(), n)) == n;
  }

  [[nodiscard]] proto::LinkStats& stats() noexcept { return decoder_.stats(); }
  [[nodiscard]] const proto::LinkStats& stats() const noexcept { return decoder_.stats(); }

  static constexpr std::size_t kMaxBytesPerPoll = 256;

 private:
  ByteLink& link_;
  proto::FrameDecoder decoder_{};
  proto::Frame frame_{};
  std::uint8_t tx_seq_ = 0;
};

}  // namespace ge::firmware
