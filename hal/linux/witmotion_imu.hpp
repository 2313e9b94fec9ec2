#pragma once
// WitmotionImu: hal::Imu for a WitMotion module on any hal::SerialPort (termios in use, the
// mock in tests). read() drains what the port has (no wait), parses it, and returns the
// newest complete sample: accel and gyro, plus attitude once an angle packet came.
// Errors: kWouldBlock (no new sample since the last read), kBadData (bytes came but every
// packet failed its checksum; counted), kDisconnected (the port is gone; the port reopens
// itself), kIo. Not thread-safe.

#include <array>
#include <cstdint>

#include "hal/imu.hpp"
#include "hal/linux/witmotion_parser.hpp"
#include "hal/serial_port.hpp"
#include "host/core/clock.hpp"

namespace ge::hal::linux_hal {

class WitmotionImu final : public Imu {
 public:
  WitmotionImu(SerialPort& port, const core::Clock& clock) noexcept : port_(port), clock_(clock) {}

  [[nodiscard]] core::Result<ImuSample> read() noexcept override;
  [[nodiscard]] const witmotion::ParserCounters& counters() const noexcept {
    return parser_.counters();
  }

 private:
  void apply(const witmotion::Packet& p) noexcept;

  SerialPort& port_;
  const core::Clock& clock_;
  witmotion::Parser parser_;
  ImuSample sample_;
  bool have_accel_ = false;
  bool have_gyro_ = false;
  bool fresh_ = false;
  std::array<std::uint8_t, 256> buf_{};
};

}  // namespace ge::hal::linux_hal
