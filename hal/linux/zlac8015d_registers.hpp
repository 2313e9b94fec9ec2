#pragma once
// ZLAC8015D dual-channel hub-motor driver: the Modbus register map (velocity mode) and pure
// decoders of register values. No I/O; the transport is modbus_rtu_link.hpp.
//
// From the ZLAC8015D Modbus manual: 0x200D control mode (3 = velocity), 0x200E control word,
// 0x2080..0x2083 accel/decel times (ms from 0 to 3000 rpm; left accel, right accel, left
// decel, right decel), 0x2088/0x2089 target speed (rpm, int16), 0x20A5/0x20A6 fault codes,
// 0x20A7..0x20AA encoder counts (int32, high word first), 0x20AB/0x20AC actual speed
// (0.1 rpm, int16). Left = channel 1, right = channel 2.

#include <array>
#include <cstdint>
#include <span>

namespace ge::hal::zlac {

inline constexpr std::uint16_t kRegControlMode = 0x200D;
inline constexpr std::uint16_t kRegControlWord = 0x200E;
inline constexpr std::uint16_t kRegAccelTimeLeft = 0x2080;    // 4 registers: accel L, R, decel L, R
inline constexpr std::uint16_t kRegTargetSpeedLeft = 0x2088;  // 2 registers: L, R
inline constexpr std::uint16_t kRegFaultLeft = 0x20A5;        // status block start
inline constexpr std::uint16_t kStatusRegisters = 8;          // 0x20A5..0x20AC

inline constexpr std::uint16_t kModeVelocity = 3;
inline constexpr std::uint16_t kCmdEstop = 0x05;
inline constexpr std::uint16_t kCmdClearFault = 0x06;
inline constexpr std::uint16_t kCmdStop = 0x07;
inline constexpr std::uint16_t kCmdEnable = 0x08;

inline constexpr std::uint32_t kAccelReferenceRpm = 3000;  // accel times are 0 -> 3000 rpm
inline constexpr std::uint16_t kMaxRampMs = 32767;

// Fault code bits (0x20A5 / 0x20A6).
enum Fault : std::uint16_t {
  kFaultOverVoltage = 0x0001,
  kFaultUnderVoltage = 0x0002,
  kFaultOverCurrent = 0x0004,
  kFaultOverload = 0x0008,
  kFaultCurrentOutOfTolerance = 0x0010,
  kFaultEncoderOutOfTolerance = 0x0020,
  kFaultSpeedOutOfTolerance = 0x0040,
  kFaultReferenceVoltage = 0x0080,
  kFaultEeprom = 0x0100,
  kFaultHall = 0x0200,
  kFaultMotorOverTemperature = 0x0400,
};

// Maps ZLAC fault code bits onto hal::MotorFault bits.
[[nodiscard]] std::uint32_t to_motor_faults(std::uint16_t zlac_fault) noexcept;

struct Status {
  std::array<std::uint16_t, 2> fault{};          // raw codes, left, right
  std::array<std::int32_t, 2> encoder_counts{};  // left, right
  std::array<std::int32_t, 2> speed_0p1rpm{};    // measured, 0.1 rpm
  bool operator==(const Status&) const = default;
};

// The 8 registers read from kRegFaultLeft. Any values decode (every bit pattern is a
// number); false only when fewer than 8 registers are given.
[[nodiscard]] bool decode_status(std::span<const std::uint16_t> regs, Status& out) noexcept;
[[nodiscard]] std::array<std::uint16_t, kStatusRegisters> encode_status(const Status& s) noexcept;

// rpm as the int16 register value, saturated.
[[nodiscard]] std::uint16_t rpm_register(std::int32_t rpm) noexcept;
[[nodiscard]] std::int16_t as_signed(std::uint16_t reg) noexcept;
// Accel or decel time register for a rate in rpm/s: ms from 0 to 3000 rpm, clamped to
// [1, kMaxRampMs].
[[nodiscard]] std::uint16_t ramp_time_ms(double rpm_per_s) noexcept;

}  // namespace ge::hal::zlac
