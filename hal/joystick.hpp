#pragma once
// Joystick (gamepad) interface: the operator's input for semi-autonomous driving (HMMR paper:
// the joystick deflection (jx, jy) becomes a goal in the world frame, eq. 8).
//
// Axes are normalised to [-1, 1] in Q15 (kAxisOne = 32767 is 1.0; the Linux joystick API's
// own range), buttons are bits. A joystick that vanishes gives kDisconnected (connected is
// false in the last state); the planner stops on that.

#include <array>
#include <cstddef>
#include <cstdint>

#include "host/core/clock.hpp"
#include "host/core/result.hpp"

namespace ge::hal {

struct JoystickState {
  static constexpr std::size_t kMaxAxes = 8;
  static constexpr std::size_t kMaxButtons = 32;
  static constexpr std::int16_t kAxisOne = 32767;  // Q15 1.0; -kAxisOne is -1.0

  core::Nanos stamp_ns = 0;  // monotonic time the newest input was taken in (0: none yet)
  std::array<std::int16_t, kMaxAxes> axes_q15{};  // in [-kAxisOne, kAxisOne]; 0 centred
  std::uint32_t buttons = 0;                      // bit i set: button i pressed
  std::uint8_t axis_count = 0;                    // axes the device has (at most kMaxAxes)
  std::uint8_t button_count = 0;
  bool connected = false;

  [[nodiscard]] constexpr bool button(std::size_t i) const noexcept {
    return i < kMaxButtons && ((buttons >> i) & 1u) != 0;
  }
  // For tools and tests; the real-time path uses axes_q15.
  [[nodiscard]] constexpr double axis(std::size_t i) const noexcept {
    return i < kMaxAxes ? static_cast<double>(axes_q15[i]) / kAxisOne : 0.0;
  }
};

// Q15 from a value in [-1, 1] (clamped), rounded to nearest.
[[nodiscard]] constexpr std::int16_t axis_q15_from(double v) noexcept {
  const double c = v < -1.0 ? -1.0 : (v > 1.0 ? 1.0 : v);
  const double scaled = c * JoystickState::kAxisOne;
  return static_cast<std::int16_t>(scaled < 0 ? scaled - 0.5 : scaled + 0.5);
}

class Joystick {
 public:
  virtual ~Joystick() = default;

  // Takes in every input pending (never blocks) and returns the current state. Errors:
  // kWouldBlock (no state known yet), kDisconnected (device gone; later calls try to reopen
  // it), kBadData, kIo. Real-time path: no allocation.
  [[nodiscard]] virtual core::Result<JoystickState> read() noexcept = 0;
};

}  // namespace ge::hal
