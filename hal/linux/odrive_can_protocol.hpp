#pragma once
// ODrive "CAN Simple" protocol, firmware 0.6 layout: pure encoders and decoders, no I/O.
//
// Identifier (11-bit): node_id << 5 | cmd_id; payloads little-endian, floats IEEE-754
// single. Decoders take any frame and check the command id, the length and the values, so
// they are safe on bytes straight off the bus (tests/fuzz/linux_can_payload_fuzz.cpp).

#include <cstdint>
#include <optional>

#include "hal/can_bus.hpp"

namespace ge::hal::odrive {

inline constexpr std::uint32_t kMaxNodeId = 0x3F;

enum class Cmd : std::uint8_t {
  kGetVersion = 0x00,
  kHeartbeat = 0x01,
  kEstop = 0x02,
  kGetError = 0x03,
  kSetAxisState = 0x07,
  kGetEncoderEstimates = 0x09,
  kSetControllerMode = 0x0B,
  kSetInputVel = 0x0D,
  kSetLimits = 0x0F,
  kGetBusVoltageCurrent = 0x17,
  kClearErrors = 0x18,
};

enum class AxisState : std::uint8_t {
  kUndefined = 0,
  kIdle = 1,
  kStartupSequence = 2,
  kFullCalibrationSequence = 3,
  kMotorCalibration = 4,
  kEncoderIndexSearch = 6,
  kEncoderOffsetCalibration = 7,
  kClosedLoopControl = 8,
};

enum class ControlMode : std::uint32_t { kVoltage = 0, kTorque = 1, kVelocity = 2, kPosition = 3 };
enum class InputMode : std::uint32_t { kInactive = 0, kPassthrough = 1, kVelRamp = 2 };

// ODriveError bits (firmware 0.6 `active_errors` / `disarm_reason`).
enum OdriveError : std::uint32_t {
  kErrInitializing = 0x1,
  kErrSystemLevel = 0x2,
  kErrTimingError = 0x4,
  kErrMissingEstimate = 0x8,
  kErrBadConfig = 0x10,
  kErrDrvFault = 0x20,
  kErrMissingInput = 0x40,
  kErrDcBusOverVoltage = 0x100,
  kErrDcBusUnderVoltage = 0x200,
  kErrDcBusOverCurrent = 0x400,
  kErrDcBusOverRegenCurrent = 0x800,
  kErrCurrentLimitViolation = 0x1000,
  kErrMotorOverTemp = 0x2000,
  kErrInverterOverTemp = 0x4000,
  kErrVelocityLimitViolation = 0x8000,
  kErrPositionLimitViolation = 0x10000,
  kErrWatchdogTimerExpired = 0x1000000,
  kErrEstopRequested = 0x2000000,
  kErrSpinoutDetected = 0x4000000,
  kErrBrakeResistorDisarmed = 0x8000000,
  kErrThermistorDisconnected = 0x10000000,
  kErrCalibrationError = 0x40000000,
};

// Maps ODriveError bits onto hal::MotorFault bits.
[[nodiscard]] std::uint32_t to_motor_faults(std::uint32_t odrive_errors) noexcept;

[[nodiscard]] constexpr std::uint32_t make_id(std::uint32_t node_id, Cmd cmd) noexcept {
  return (node_id & kMaxNodeId) << 5 | static_cast<std::uint32_t>(cmd);
}
[[nodiscard]] constexpr std::uint32_t node_of(std::uint32_t id) noexcept {
  return (id >> 5) & kMaxNodeId;
}
[[nodiscard]] constexpr std::uint8_t cmd_of(std::uint32_t id) noexcept {
  return static_cast<std::uint8_t>(id & 0x1F);
}

struct Heartbeat {
  std::uint32_t axis_error = 0;  // OdriveError bits
  AxisState axis_state = AxisState::kUndefined;
  std::uint8_t procedure_result = 0;
  bool trajectory_done = false;
  bool operator==(const Heartbeat&) const = default;
};

struct EncoderEstimates {
  float pos_rev = 0.0F;
  float vel_rev_s = 0.0F;
  bool operator==(const EncoderEstimates&) const = default;
};

struct ErrorStatus {
  std::uint32_t active_errors = 0;
  std::uint32_t disarm_reason = 0;
  bool operator==(const ErrorStatus&) const = default;
};

struct ControllerMode {
  ControlMode control_mode = ControlMode::kVelocity;
  InputMode input_mode = InputMode::kVelRamp;
  bool operator==(const ControllerMode&) const = default;
};

struct InputVel {
  float vel_rev_s = 0.0F;
  float torque_ff_nm = 0.0F;
  bool operator==(const InputVel&) const = default;
};

struct Limits {
  float vel_limit_rev_s = 0.0F;
  float current_limit_a = 0.0F;
  bool operator==(const Limits&) const = default;
};

// --- Encoders: the frame for node_id (standard 11-bit id, dlc 8 unless noted) ----------
[[nodiscard]] CanFrame encode_heartbeat(std::uint32_t node_id, const Heartbeat& hb) noexcept;
[[nodiscard]] CanFrame encode_encoder_estimates(std::uint32_t node_id,
                                                const EncoderEstimates& e) noexcept;
[[nodiscard]] CanFrame encode_error_status(std::uint32_t node_id, const ErrorStatus& e) noexcept;
[[nodiscard]] CanFrame encode_estop(std::uint32_t node_id) noexcept;  // dlc 0
[[nodiscard]] CanFrame encode_set_axis_state(std::uint32_t node_id, AxisState s) noexcept;
[[nodiscard]] CanFrame encode_set_controller_mode(std::uint32_t node_id,
                                                  const ControllerMode& m) noexcept;
[[nodiscard]] CanFrame encode_set_input_vel(std::uint32_t node_id, const InputVel& v) noexcept;
[[nodiscard]] CanFrame encode_set_limits(std::uint32_t node_id, const Limits& l) noexcept;
[[nodiscard]] CanFrame encode_clear_errors(std::uint32_t node_id) noexcept;  // dlc 1
// Remote (RTR) request for a cyclic message, e.g. kGetEncoderEstimates or kGetError.
[[nodiscard]] CanFrame encode_request(std::uint32_t node_id, Cmd cmd) noexcept;

// --- Decoders: nullopt unless the frame is exactly that message -------------------------
// (standard id, not remote, the right command and length, finite floats, known enums).
[[nodiscard]] std::optional<Heartbeat> decode_heartbeat(const CanFrame& f) noexcept;
[[nodiscard]] std::optional<EncoderEstimates> decode_encoder_estimates(const CanFrame& f) noexcept;
[[nodiscard]] std::optional<ErrorStatus> decode_error_status(const CanFrame& f) noexcept;
[[nodiscard]] std::optional<AxisState> decode_set_axis_state(const CanFrame& f) noexcept;
[[nodiscard]] std::optional<ControllerMode> decode_set_controller_mode(const CanFrame& f) noexcept;
[[nodiscard]] std::optional<InputVel> decode_set_input_vel(const CanFrame& f) noexcept;
[[nodiscard]] std::optional<Limits> decode_set_limits(const CanFrame& f) noexcept;

}  // namespace ge::hal::odrive
