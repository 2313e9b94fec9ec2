#pragma once
// Byte-stream serial port (UART, USB CDC, RS-485 half duplex).

#include <cstddef>
#include <cstdint>
#include <span>

#include "host/core/clock.hpp"
#include "host/core/result.hpp"

namespace ge::hal {

class SerialPort {
 public:
  virtual ~SerialPort() = default;
  // Writes all of data or fails. Errors: kTimeout, kDisconnected, kIo.
  [[nodiscard]] virtual core::Status write(std::span<const std::uint8_t> data) noexcept = 0;
  // Reads what is available, waiting at most timeout_ns for the first byte. Returns the
  // number of bytes read (>= 1). Errors: kWouldBlock (nothing in time), kDisconnected, kIo.
  [[nodiscard]] virtual core::Result<std::size_t> read(std::span<std::uint8_t> buf,
                                                       core::Nanos timeout_ns) noexcept = 0;
  // Discards unread input.
  virtual void flush_input() noexcept = 0;
};

}  // namespace ge::hal
