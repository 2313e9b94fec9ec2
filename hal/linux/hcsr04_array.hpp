#pragma once
// Hcsr04Array: hal::RangeSensorArray for HC-SR04 rangers on GPIO lines (one trigger output
// and one both-edge echo input each: gpiod_line.hpp on a Pi, mocks in tests).
//
// measure_next() fires the next sensor in turn and times its echo (hcsr04_echo_timer.hpp),
// waiting on the echo line up to ~50 ms, so it runs on a ranger thread, not in a stage. It
// keeps at least min_interval_ns between pings so that one sensor's echo has died before the
// next fires (60 ms per ping, as the datasheet asks). read() returns the latest readings and
// never waits. Faults (stuck line, no pulse) read kFault and are counted per sensor.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "hal/gpio_line.hpp"
#include "hal/linux/hcsr04_echo_timer.hpp"
#include "hal/range_sensor.hpp"
#include "host/core/clock.hpp"

namespace ge::hal::linux_hal {

struct Hcsr04Sensor {
  GpioLine* trigger = nullptr;
  GpioLine* echo = nullptr;
  hcsr04::EchoLimits limits;
};

class Hcsr04Array final : public RangeSensorArray {
 public:
  static constexpr core::Nanos kDefaultIntervalNs = 60 * core::kNanosPerMilli;
  // Start-up path (allocates the reading and counter tables).
  Hcsr04Array(std::span<const Hcsr04Sensor> sensors, const core::Clock& clock,
              core::Nanos min_interval_ns = kDefaultIntervalNs);

  [[nodiscard]] std::size_t count() const noexcept override { return sensors_.size(); }
  [[nodiscard]] core::Status read(std::span<RangeReading> out) noexcept override;

  // Fires the next sensor and times its echo. kWouldBlock when called before
  // min_interval_ns has passed since the previous ping; kIo/kDisconnected from the lines.
  [[nodiscard]] core::Status measure_next() noexcept;
  void set_temperature_c(double celsius) noexcept;
  [[nodiscard]] std::uint64_t fault_count(std::size_t sensor) const noexcept {
    return faults_[sensor];
  }
  [[nodiscard]] std::uint64_t no_echo_count(std::size_t sensor) const noexcept {
    return no_echo_[sensor];
  }

 private:
  std::vector<Hcsr04Sensor> sensors_;
  std::vector<RangeReading> readings_;
  std::vector<std::uint64_t> faults_;
  std::vector<std::uint64_t> no_echo_;
  const core::Clock& clock_;
  core::Nanos min_interval_ns_;
  core::Nanos last_ping_ns_ = 0;
  bool pinged_ = false;
  std::size_t next_ = 0;
};

}  // namespace ge::hal::linux_hal
