#pragma once
// SocketCanBus: hal::CanBus on a Linux CAN_RAW socket.
//
// open("can0") binds a raw socket to the interface, asks for every error frame and for
// kernel receive timestamps. Error frames never reach the caller: they move state()
// (warning, passive, bus-off, restarted) and the counters. The socket can also be handed in
// (SocketCanBus(UniqueFd)), so the hal tests run the same code over a
// socketpair(AF_UNIX, SOCK_SEQPACKET) whose packets are struct can_frame.
//
// Receive filters go to the kernel (CAN_RAW_FILTER) where the socket takes them, and are
// also applied here, so the hal::CanFilter rule (extended flags must agree) holds exactly
// on any socket. Not thread-safe: one thread sends and receives.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "hal/can_bus.hpp"
#include "hal/linux/unique_fd.hpp"

namespace ge::hal::linux_hal {

struct SocketCanCounters {
  std::uint64_t rx_frames = 0;
  std::uint64_t tx_frames = 0;
  std::uint64_t error_frames = 0;  // error frames received (any class)
  std::uint64_t bus_off_events = 0;
  std::uint64_t restarts = 0;       // controller restarted after bus-off
  std::uint64_t tx_queue_full = 0;  // send() answered kExhausted
  std::uint64_t filtered_out = 0;   // frames received and dropped by the filters
};

class SocketCanBus final : public CanBus {
 public:
  static constexpr std::size_t kMaxFilters = 32;

  // Opens a CAN_RAW socket bound to interface (e.g. "can0", "vcan0"). Start-up path.
  // Errors: kInvalidArgument (name too long), kDisconnected (no such interface), kIo.
  [[nodiscard]] static core::Result<SocketCanBus> open(const std::string& interface);

  // Takes over a connected socket carrying struct can_frame packets (a CAN_RAW socket or
  // one end of a socketpair). It is made non-blocking; timestamps are asked for.
  explicit SocketCanBus(UniqueFd socket) noexcept;
  SocketCanBus(SocketCanBus&&) noexcept = default;
  SocketCanBus& operator=(SocketCanBus&&) noexcept = default;
  ~SocketCanBus() override = default;

  [[nodiscard]] core::Status send(const CanFrame& frame) noexcept override;
  [[nodiscard]] core::Result<CanFrame> receive(core::Nanos timeout_ns) noexcept override;
  [[nodiscard]] core::Status set_filters(std::span<const CanFilter> filters) override;
  [[nodiscard]] CanBusState state() const noexcept override { return state_; }

  [[nodiscard]] const SocketCanCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] int fd() const noexcept { return fd_.get(); }
  // True when the last frame came with a kernel timestamp (not the receive-time clock).
  [[nodiscard]] bool kernel_timestamps() const noexcept { return kernel_stamps_; }

 private:
  void enable_timestamps() noexcept;
  void on_error_frame(std::uint32_t can_id, const std::array<std::uint8_t, 8>& data) noexcept;
  [[nodiscard]] bool passes_filters(const CanFrame& frame) const noexcept;

  UniqueFd fd_;
  CanBusState state_ = CanBusState::kActive;
  SocketCanCounters counters_;
  std::array<CanFilter, kMaxFilters> filters_{};
  std::size_t filter_count_ = 0;
  bool kernel_stamps_ = false;
};

}  // namespace ge::hal::linux_hal
