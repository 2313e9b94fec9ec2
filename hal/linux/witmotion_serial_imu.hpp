#pragma once
// WitmotionSerialImu: the WitMotion IMU together with the termios port it owns, so the
// composition root can hold one hal::Imu for `imu.driver: witmotion`. The port reopens
// itself with back-off when the USB adapter comes back.

#include "hal/linux/termios_serial_port.hpp"
#include "hal/linux/witmotion_imu.hpp"

namespace ge::hal::linux_hal {

class WitmotionSerialImu final : public Imu {
 public:
  WitmotionSerialImu(const core::Clock& clock, SerialConfig config)
      : port_(clock, std::move(config)), imu_(port_, clock) {}

  // Opens the port now (start-up), so a wrong path fails before the robot moves.
  [[nodiscard]] core::Status open() noexcept { return port_.open(); }
  [[nodiscard]] core::Result<ImuSample> read() noexcept override { return imu_.read(); }

  [[nodiscard]] const witmotion::ParserCounters& counters() const noexcept {
    return imu_.counters();
  }

 private:
  TermiosSerialPort port_;  // declared before imu_, which refers to it
  WitmotionImu imu_;
};

}  // namespace ge::hal::linux_hal
