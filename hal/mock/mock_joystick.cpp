#include "hal/mock/mock_joystick.hpp"

#include <algorithm>

namespace ge::hal::mock {

using core::ErrorCode;
using core::make_error;

MockJoystick::MockJoystick(const core::Clock& clock, std::uint8_t axis_count,
                           std::uint8_t button_count) noexcept
    : clock_(clock) {
  current_.axis_count = std::min<std::uint8_t>(axis_count, JoystickState::kMaxAxes);
  current_.button_count = std::min<std::uint8_t>(button_count, JoystickState::kMaxButtons);
  current_.connected = true;
}

core::Status MockJoystick::set_axis(std::size_t i, std::int32_t q15) noexcept {
  if (i >= current_.axis_count) {
    return make_error(ErrorCode::kInvalidArgument, "MockJoystick::set_axis: no such axis");
  }
  current_.axes_q15[i] = static_cast<std::int16_t>(
      std::clamp<std::int32_t>(q15, -JoystickState::kAxisOne, JoystickState::kAxisOne));
  touched_ = true;
  input_ns_ = clock_.now_ns();
  return {};
}

core::Status MockJoystick::set_button(std::size_t i, bool pressed) noexcept {
  if (i >= current_.button_count) {
    return make_error(ErrorCode::kInvalidArgument, "MockJoystick::set_button: no such button");
  }
  const std::uint32_t bit = 1u << i;
  current_.buttons = pressed ? (current_.buttons | bit) : (current_.buttons & ~bit);
  touched_ = true;
  input_ns_ = clock_.now_ns();
  return {};
}

core::Status MockJoystick::script(const JoystickInput& input) noexcept {
  if (script_next_ == script_size_) script_next_ = script_size_ = 0;  // all applied: reuse
  if (script_size_ > 0 && input.at_ns < script_[script_size_ - 1].at_ns) {
    return make_error(ErrorCode::kInvalidArgument,
                      "MockJoystick::script: inputs must be in time order");
  }
  if (script_size_ == kScriptCapacity) {
    return make_error(ErrorCode::kExhausted, "MockJoystick::script: script full");
  }
  script_[script_size_++] = input;
  return {};
}

core::Result<JoystickState> MockJoystick::read() noexcept {
  const FaultAction fault = faults_.on_call();
  // Scripted inputs happen on the clock whatever the faults: a dropped read misses nothing
  // that a later read would not show.
  const core::Nanos now = clock_.now_ns();
  while (script_next_ < script_size_ && script_[script_next_].at_ns <= now) {
    const JoystickInput& in = script_[script_next_++];
    for (std::size_t i = 0; i < JoystickState::kMaxAxes; ++i) {
      current_.axes_q15[i] = i < current_.axis_count ? std::clamp<std::int16_t>(
                                                           in.axes_q15[i], -JoystickState::kAxisOne,
                                                           JoystickState::kAxisOne)
                                                     : 0;
    }
    const std::uint32_t mask =
        current_.button_count >= 32 ? ~0u : ((1u << current_.button_count) - 1u);
    current_.buttons = in.buttons & mask;
    touched_ = true;
    input_ns_ = in.at_ns;
  }
  if (fault.disconnected) {
    have_delivered_ = false;
    return injected_disconnect();
  }
  if (!touched_) {
    return make_error(ErrorCode::kWouldBlock, "MockJoystick::read: no input yet");
  }
  if (fault.error != ErrorCode::kOk) return injected_error(fault.error);
  if (fault.drop) {
    return make_error(ErrorCode::kWouldBlock, "MockJoystick::read: input dropped (injected)");
  }
  if (!(fault.stuck && have_delivered_)) {
    delivered_ = current_;
    delivered_.stamp_ns = input_ns_;
    have_delivered_ = true;
  }
  JoystickState s = delivered_;
  s.connected = true;
  if (fault.stuck) s.stamp_ns = now;  // a frozen driver that keeps stamping
  s.stamp_ns -= fault.lag_ns;
  return s;
}

}  // namespace ge::hal::mock
