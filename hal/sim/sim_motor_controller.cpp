#include "hal/sim/sim_motor_controller.hpp"

#include <cmath>

namespace ge::hal::sim {

using core::ErrorCode;
using core::make_error;

core::Status SimMotorController::enable() {
  if (command_faults_.disconnected()) return mock::injected_disconnect();
  enabled_ = true;
  estopped_ = false;
  return core::Status::ok_status();
}

core::Status SimMotorController::disable() noexcept {
  if (command_faults_.disconnected()) return mock::injected_disconnect();
  enabled_ = false;
  world_.command_tracks(0.0, 0.0);  // ramps down within the deceleration limit
  return core::Status::ok_status();
}

core::Status SimMotorController::set_velocity(const MotorCommand& cmd) noexcept {
  const mock::FaultAction fault = command_faults_.on_call();
  if (fault.disconnected) return mock::injected_disconnect();
  if (!enabled_) {
    return make_error(ErrorCode::kStopped, "SimMotorController::set_velocity: not enabled");
  }
  if (fault.error != ErrorCode::kOk) return mock::injected_error(fault.error);
  if (fault.drop) return core::Status::ok_status();
  last_command_ = cmd;
  world_.command_tracks(cmd.left_mm_s, cmd.right_mm_s);
  return core::Status::ok_status();
}

core::Status SimMotorController::estop() noexcept {
  if (command_faults_.disconnected()) return mock::injected_disconnect();
  enabled_ = false;
  estopped_ = true;
  world_.command_tracks(0.0, 0.0);
  return core::Status::ok_status();
}

core::Status SimMotorController::clear_faults() {
  if (command_faults_.disconnected()) return mock::injected_disconnect();
  return core::Status::ok_status();
}

core::Result<MotorState> SimMotorController::state() noexcept {
  const mock::FaultAction fault = state_faults_.on_call();
  if (fault.disconnected) return mock::injected_disconnect();
  if (fault.error != ErrorCode::kOk) return mock::injected_error(fault.error);
  if (fault.drop) {
    return make_error(ErrorCode::kWouldBlock, "SimMotorController::state: dropped (injected)");
  }
  const core::Nanos now = world_.now_ns();
  if (fault.stuck && delivered_) {
    MotorState s = *delivered_;
    s.stamp_ns = now - fault.lag_ns;
    return s;
  }
  const BaseState& b = world_.base();
  MotorState s;
  s.stamp_ns = now - fault.lag_ns;
  for (std::size_t i = 0; i < 2; ++i) {
    s.velocity_mm_s[i] = static_cast<std::int32_t>(std::lround(b.track_mm_s[i]));
    s.encoder_counts[i] = b.encoder_counts[i];
    if (estopped_) s.faults[i] = kMotorFaultEstop;
  }
  s.enabled = enabled_;
  delivered_ = s;
  return s;
}

}  // namespace ge::hal::sim
