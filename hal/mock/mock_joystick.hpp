#pragma once
// MockJoystick: a joystick whose axes and buttons the test sets, directly or as a script of
// timed inputs on the injected clock, with fault injection. Behaviour and knobs: README.md.

#include <array>
#include <cstddef>
#include <cstdint>

#include "hal/joystick.hpp"
#include "hal/mock/fault_script.hpp"

namespace ge::hal::mock {

// One scripted input: from at_ns on (clock time), the axes and buttons are these.
struct JoystickInput {
  core::Nanos at_ns = 0;
  std::array<std::int16_t, JoystickState::kMaxAxes> axes_q15{};
  std::uint32_t buttons = 0;
};

class MockJoystick final : public Joystick {
 public:
  static constexpr std::size_t kScriptCapacity = 64;

  MockJoystick(const core::Clock& clock, std::uint8_t axis_count = 2,
               std::uint8_t button_count = 4) noexcept;

  [[nodiscard]] core::Result<JoystickState> read() noexcept override;

  // Immediate inputs (kInvalidArgument for an index beyond the counts); q15 is clamped to
  // [-kAxisOne, kAxisOne].
  [[nodiscard]] core::Status set_axis(std::size_t i, std::int32_t q15) noexcept;
  [[nodiscard]] core::Status set_button(std::size_t i, bool pressed) noexcept;
  // Scripted inputs, applied by read() once the clock reaches at_ns, in order. at_ns must
  // not go backwards (kInvalidArgument); kExhausted beyond kScriptCapacity pending.
  [[nodiscard]] core::Status script(const JoystickInput& input) noexcept;
  [[nodiscard]] std::size_t script_pending() const noexcept { return script_size_ - script_next_; }

  // Script for read(): every read() call counts.
  [[nodiscard]] FaultScript& faults() noexcept { return faults_; }

 private:
  const core::Clock& clock_;
  JoystickState current_{};
  JoystickState delivered_{};
  bool have_delivered_ = false;
  bool touched_ = false;  // an input was set or applied: there is a state to report
  core::Nanos input_ns_ = 0;
  std::array<JoystickInput, kScriptCapacity> script_{};
  std::size_t script_size_ = 0;
  std::size_t script_next_ = 0;
  FaultScript faults_;
};

}  // namespace ge::hal::mock
