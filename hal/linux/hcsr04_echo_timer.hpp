#pragma once
// HC-SR04 echo timing: a pure state machine from trigger and echo edges to a range reading.
// No I/O; hcsr04_array.hpp drives it from GPIO lines, the tests from scripted edges.
//
// After a 10 us trigger pulse the sensor raises echo (within ~0.5 ms) and holds it for the
// round trip of the ping: 58 us per cm at 20 C. With nothing in range it holds it ~38 ms.
// The speed of sound is corrected for air temperature, c = 331.3 * sqrt(1 + T / 273.15) m/s.
// Faults: echo already high at trigger time (stuck high, or the last ping still ringing),
// no rising edge within rise_timeout (sensor missing, unpowered or the line stuck low),
// a falling edge without a rising one.

#include <cstdint>
#include <optional>

#include "hal/gpio_line.hpp"
#include "hal/range_sensor.hpp"
#include "host/core/clock.hpp"

namespace ge::hal::hcsr04 {

struct EchoLimits {
  std::uint32_t min_mm = 20;
  std::uint32_t max_mm = 4000;
  core::Nanos rise_timeout_ns = 10 * core::kNanosPerMilli;
  core::Nanos no_echo_width_ns = 36 * core::kNanosPerMilli;  // pulses this long: nothing there
  core::Nanos fall_timeout_ns = 45 * core::kNanosPerMilli;   // echo stuck high after rising
  double temperature_c = 20.0;
};

// Speed of sound in mm per microsecond at temperature_c (0.3434 at 20 C).
[[nodiscard]] double speed_of_sound_mm_per_us(double temperature_c) noexcept;
// One-way distance for an echo pulse width.
[[nodiscard]] std::uint32_t echo_width_to_mm(core::Nanos width_ns, double temperature_c) noexcept;

class EchoTimer {
 public:
  explicit EchoTimer(const EchoLimits& limits) noexcept : limits_(limits) {}

  // The trigger pulse ended at trigger_ns; echo_high is the echo level just before it.
  // Returns a reading at once when the line is already high (kFault).
  [[nodiscard]] std::optional<RangeReading> on_trigger(core::Nanos trigger_ns,
                                                       bool echo_high) noexcept;
  // An edge on the echo line. Returns the reading when it completes one.
  [[nodiscard]] std::optional<RangeReading> on_edge(const EdgeEvent& e) noexcept;
  // No edge came until now_ns: the reading when a time-out expired (kFault or kNoEcho).
  [[nodiscard]] std::optional<RangeReading> on_timeout(core::Nanos now_ns) noexcept;

  [[nodiscard]] bool waiting() const noexcept { return phase_ != Phase::kIdle; }
  // When the next time-out falls, while waiting.
  [[nodiscard]] core::Nanos deadline_ns() const noexcept;

 private:
  enum class Phase : std::uint8_t { kIdle, kWaitRise, kWaitFall };
  [[nodiscard]] RangeReading finish(RangeStatus status, std::uint32_t mm,
                                    core::Nanos stamp) noexcept;

  EchoLimits limits_;
  Phase phase_ = Phase::kIdle;
  core::Nanos trigger_ns_ = 0;
  core::Nanos rise_ns_ = 0;
};

}  // namespace ge::hal::hcsr04
