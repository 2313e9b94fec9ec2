#pragma once
// TermiosSerialPort: hal::SerialPort on a tty (USB-serial adapter, UART, pty) in raw mode.
//
// Raw 8N1, no flow control, non-blocking with poll() for the time-outs. A port that goes
// away (USB adapter unplugged: read() gives EIO or end of file, poll() POLLHUP) is closed
// and reported kDisconnected; the next call reopens the same path, at most once per
// reopen_interval_ns on the injected clock, so a missing device is not hammered.
// Not thread-safe.

#include <cstdint>
#include <span>
#include <string>

#include "hal/linux/unique_fd.hpp"
#include "hal/serial_port.hpp"
#include "host/core/clock.hpp"

namespace ge::hal::linux_hal {

struct SerialConfig {
  std::string device = "/dev/ttyUSB0";
  std::uint32_t baud = 115200;  // 1200 .. 4000000, a standard rate
  core::Nanos write_timeout_ns = 100 * core::kNanosPerMilli;
  core::Nanos reopen_interval_ns = 500 * core::kNanosPerMilli;
};

struct SerialCounters {
  std::uint64_t bytes_read = 0;
  std::uint64_t bytes_written = 0;
  std::uint64_t disconnects = 0;
  std::uint64_t reconnects = 0;
};

class TermiosSerialPort final : public SerialPort {
 public:
  TermiosSerialPort(const core::Clock& clock, SerialConfig config);

  // Opens now (start-up). Errors: kInvalidArgument (unsupported baud), kDisconnected (no
  // such device or no permission: the message says which), kIo.
  [[nodiscard]] core::Status open() noexcept;
  [[nodiscard]] bool is_open() const noexcept { return fd_.valid(); }

  [[nodiscard]] core::Status write(std::span<const std::uint8_t> data) noexcept override;
  [[nodiscard]] core::Result<std::size_t> read(std::span<std::uint8_t> buf,
                                               core::Nanos timeout_ns) noexcept override;
  void flush_input() noexcept override;

  [[nodiscard]] const SerialCounters& counters() const noexcept { return counters_; }

 private:
  [[nodiscard]] core::Status ensure_open() noexcept;
  [[nodiscard]] core::Error lost(int err) noexcept;

  const core::Clock& clock_;
  SerialConfig config_;
  UniqueFd fd_;
  bool opened_once_ = false;
  core::Nanos last_open_attempt_ns_ = 0;
  SerialCounters counters_;
};

}  // namespace ge::hal::linux_hal
