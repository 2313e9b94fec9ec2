#include "hal/linux/odrive_can_protocol.hpp"

#include <bit>
#include <cmath>
#include <cstring>

#include "hal/motor_controller.hpp"

namespace ge::hal::odrive {

namespace {

void put_u32(CanFrame& f, std::size_t at, std::uint32_t v) noexcept {
  for (std::size_t i = 0; i < 4; ++i) f.data[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
[[nodiscard]] std::uint32_t get_u32(const CanFrame& f, std::size_t at) noexcept {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(f.data[at + i]) << (8 * i);
  return v;
}
void put_f32(CanFrame& f, std::size_t at, float v) noexcept {
  put_u32(f, at, std::bit_cast<std::uint32_t>(v));
}
[[nodiscard]] float get_f32(const CanFrame& f, std::size_t at) noexcept {
  return std::bit_cast<float>(get_u32(f, at));
}

[[nodiscard]] CanFrame frame(std::uint32_t node_id, Cmd cmd, std::uint8_t dlc) noexcept {
  CanFrame f;
  f.id = make_id(node_id, cmd);
  f.dlc = dlc;
  return f;
}

[[nodiscard]] bool is(const CanFrame& f, Cmd cmd, std::uint8_t min_dlc) noexcept {
  return !f.extended && !f.remote && f.id <= 0x7FF &&
         cmd_of(f.id) == static_cast<std::uint8_t>(cmd) && f.dlc >= min_dlc && f.dlc <= 8;
}

[[nodiscard]] bool known_state(std::uint32_t s) noexcept {
  switch (s) {
    case 0:
    case 1:
    case 2:
    case 3:
    case 4:
    case 6:
    case 7:
    case 8: return true;
    default: return s <= 13;  // later 0.6 states (lockin spin, homing, ...) are valid too
  }
}

}  // namespace

std::uint32_t to_motor_faults(std::uint32_t e) noexcept {
  std::uint32_t m = kMotorFaultNone;
  if ((e & (kErrDcBusOverCurrent | kErrCurrentLimitViolation | kErrDrvFault)) != 0)
    m |= kMotorFaultOverCurrent;
  if ((e & (kErrDcBusOverVoltage | kErrDcBusOverRegenCurrent | kErrBrakeResistorDisarmed)) != 0)
    m |= kMotorFaultOverVoltage;
  if ((e & kErrDcBusUnderVoltage) != 0) m |= kMotorFaultUnderVoltage;
  if ((e & (kErrMotorOverTemp | kErrInverterOverTemp | kErrThermistorDisconnected)) != 0)
    m |= kMotorFaultOverTemperature;
  if ((e & (kErrMissingEstimate | kErrSpinoutDetected | kErrCalibrationError)) != 0)
    m |= kMotorFaultEncoder;
  if ((e & (kErrWatchdogTimerExpired | kErrMissingInput)) != 0) m |= kMotorFaultCommLost;
  if ((e & kErrEstopRequested) != 0) m |= kMotorFaultEstop;
  const std::uint32_t known =
      kErrDcBusOverCurrent | kErrCurrentLimitViolation | kErrDrvFault | kErrDcBusOverVoltage |
      kErrDcBusOverRegenCurrent | kErrBrakeResistorDisarmed | kErrDcBusUnderVoltage |
      kErrMotorOverTemp | kErrInverterOverTemp | kErrThermistorDisconnected | kErrMissingEstimate |
      kErrSpinoutDetected | kErrCalibrationError | kErrWatchdogTimerExpired | kErrMissingInput |
      kErrEstopRequested;
  if ((e & ~known) != 0) m |= kMotorFaultOther;
  return m;
}

CanFrame encode_heartbeat(std::uint32_t node_id, const Heartbeat& hb) noexcept {
  CanFrame f = frame(node_id, Cmd::kHeartbeat, 8);
  put_u32(f, 0, hb.axis_error);
  f.data[4] = static_cast<std::uint8_t>(hb.axis_state);
  f.data[5] = hb.procedure_result;
  f.data[6] = hb.trajectory_done ? 1 : 0;
  return f;
}

CanFrame encode_encoder_estimates(std::uint32_t node_id, const EncoderEstimates& e) noexcept {
  CanFrame f = frame(node_id, Cmd::kGetEncoderEstimates, 8);
  put_f32(f, 0, e.pos_rev);
  put_f32(f, 4, e.vel_rev_s);
  return f;
}

CanFrame encode_error_status(std::uint32_t node_id, const ErrorStatus& e) noexcept {
  CanFrame f = frame(node_id, Cmd::kGetError, 8);
  put_u32(f, 0, e.active_errors);
  put_u32(f, 4, e.disarm_reason);
  return f;
}

CanFrame encode_estop(std::uint32_t node_id) noexcept {
  return frame(node_id, Cmd::kEstop, 0);
}

CanFrame encode_set_axis_state(std::uint32_t node_id, AxisState s) noexcept {
  CanFrame f = frame(node_id, Cmd::kSetAxisState, 4);
  put_u32(f, 0, static_cast<std::uint32_t>(s));
  return f;
}

CanFrame encode_set_controller_mode(std::uint32_t node_id, const ControllerMode& m) noexcept {
  CanFrame f = frame(node_id, Cmd::kSetControllerMode, 8);
  put_u32(f, 0, static_cast<std::uint32_t>(m.control_mode));
  put_u32(f, 4, static_cast<std::uint32_t>(m.input_mode));
  return f;
}

CanFrame encode_set_input_vel(std::uint32_t node_id, const InputVel& v) noexcept {
  CanFrame f = frame(node_id, Cmd::kSetInputVel, 8);
  put_f32(f, 0, v.vel_rev_s);
  put_f32(f, 4, v.torque_ff_nm);
  return f;
}

CanFrame encode_set_limits(std::uint32_t node_id, const Limits& l) noexcept {
  CanFrame f = frame(node_id, Cmd::kSetLimits, 8);
  put_f32(f, 0, l.vel_limit_rev_s);
  put_f32(f, 4, l.current_limit_a);
  return f;
}

CanFrame encode_clear_errors(std::uint32_t node_id) noexcept {
  CanFrame f = frame(node_id, Cmd::kClearErrors, 1);
  f.data[0] = 0;  // identify: no LED blinking
  return f;
}

CanFrame encode_request(std::uint32_t node_id, Cmd cmd) noexcept {
  CanFrame f = frame(node_id, cmd, 8);  // ODrive answers an RTR of any dlc; 8 is the reply's
  f.remote = true;
  return f;
}

std::optional<Heartbeat> decode_heartbeat(const CanFrame& f) noexcept {
  if (!is(f, Cmd::kHeartbeat, 5)) return std::nullopt;
  if (!known_state(f.data[4])) return std::nullopt;
  Heartbeat hb;
  hb.axis_error = get_u32(f, 0);
  hb.axis_state = static_cast<AxisState>(f.data[4]);
  hb.procedure_result = f.dlc > 5 ? f.data[5] : 0;
  hb.trajectory_done = f.dlc > 6 && f.data[6] != 0;
  return hb;
}

std::optional<EncoderEstimates> decode_encoder_estimates(const CanFrame& f) noexcept {
  if (!is(f, Cmd::kGetEncoderEstimates, 8)) return std::nullopt;
  const EncoderEstimates e{get_f32(f, 0), get_f32(f, 4)};
  if (!std::isfinite(e.pos_rev) || !std::isfinite(e.vel_rev_s)) return std::nullopt;
  return e;
}

std::optional<ErrorStatus> decode_error_status(const CanFrame& f) noexcept {
  if (!is(f, Cmd::kGetError, 8)) return std::nullopt;
  return ErrorStatus{get_u32(f, 0), get_u32(f, 4)};
}

std::optional<AxisState> decode_set_axis_state(const CanFrame& f) noexcept {
  if (!is(f, Cmd::kSetAxisState, 4)) return std::nullopt;
  const std::uint32_t s = get_u32(f, 0);
  if (!known_state(s)) return std::nullopt;
  return static_cast<AxisState>(s);
}

std::optional<ControllerMode> decode_set_controller_mode(const CanFrame& f) noexcept {
  if (!is(f, Cmd::kSetControllerMode, 8)) return std::nullopt;
  const std::uint32_t c = get_u32(f, 0);
  const std::uint32_t i = get_u32(f, 4);
  if (c > 3 || i > 7) return std::nullopt;
  return ControllerMode{static_cast<ControlMode>(c), static_cast<InputMode>(i)};
}

std::optional<InputVel> decode_set_input_vel(const CanFrame& f) noexcept {
  if (!is(f, Cmd::kSetInputVel, 8)) return std::nullopt;
  const InputVel v{get_f32(f, 0), get_f32(f, 4)};
  if (!std::isfinite(v.vel_rev_s) || !std::isfinite(v.torque_ff_nm)) return std::nullopt;
  return v;
}

std::optional<Limits> decode_set_limits(const CanFrame& f) noexcept {
  if (!is(f, Cmd::kSetLimits, 8)) return std::nullopt;
  const Limits l{get_f32(f, 0), get_f32(f, 4)};
  if (!std::isfinite(l.vel_limit_rev_s) || !std::isfinite(l.current_limit_a)) return std::nullopt;
  return l;
}

}  // namespace ge::hal::odrive
