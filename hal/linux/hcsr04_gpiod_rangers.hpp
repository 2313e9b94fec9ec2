#pragma once
// Hcsr04GpiodRangers: HC-SR04 sonars on libgpiod lines, owning the lines, for
// `rangers.driver: hcsr04`. read() first fires the next sensor in turn when its slot in the
// 60 ms cycle has come (Hcsr04Array::measure_next(), which waits for the echo: up to about
// 45 ms), then reports the latest reading of every sensor. So call it from the ranger
// lane, never from a frame stage. Part of ge_hal_gpiod.

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "hal/linux/gpiod_line.hpp"
#include "hal/linux/hcsr04_array.hpp"

namespace ge::hal::linux_hal {

struct Hcsr04Wiring {
  std::string chip = "gpiochip0";  // name or path
  unsigned trigger_line = 0;       // line offsets on that chip
  unsigned echo_line = 0;
  hcsr04::EchoLimits limits;
};

class Hcsr04GpiodRangers final : public RangeSensorArray {
 public:
  // Requests every line (start-up). On failure, failed_sensor says which sensor's line.
  [[nodiscard]] static core::Result<std::unique_ptr<Hcsr04GpiodRangers>> open(
      std::span<const Hcsr04Wiring> wiring, const core::Clock& clock, std::size_t& failed_sensor);

  [[nodiscard]] std::size_t count() const noexcept override { return array_->count(); }
  [[nodiscard]] core::Status read(std::span<RangeReading> out) noexcept override;
  [[nodiscard]] Hcsr04Array& array() noexcept { return *array_; }

 private:
  Hcsr04GpiodRangers() = default;

  std::vector<GpiodLine> lines_;  // reserved once: Hcsr04Sensor points into it
  std::unique_ptr<Hcsr04Array> array_;
};

}  // namespace ge::hal::linux_hal
