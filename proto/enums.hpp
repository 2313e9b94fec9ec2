#pragma once
// Enumerations and bit sets carried in the generated messages' raw integer fields.
// Values are wire values: append, never renumber.

#include <cstdint>

namespace ge::proto {

// Frame header version byte. Bump when any payload layout changes; Hello's layout is
// frozen so that two sides of different versions can still tell each other so.
inline constexpr std::uint8_t kProtocolVersion = 1;
inline constexpr std::uint8_t kMinProtocolVersion = 1;

enum class Role : std::uint8_t { kHost = 0, kMcu = 1 };

// Mirrors hal::RangeStatus value for value (the host driver static_asserts it).
enum class RangeStatus : std::uint8_t { kValid, kNoEcho, kTooClose, kFault, kNotYet };

enum class ResetCause : std::uint8_t {
  kUnknown = 0,
  kPowerOn = 1,
  kPin = 2,       // NRST pin (reset button, debugger)
  kSoftware = 3,  // SYSRESETREQ
  kIndependentWatchdog = 4,
  kWindowWatchdog = 5,
  kBrownOut = 6,
  kLowPower = 7,
};

enum class FailsafeState : std::uint8_t {
  kDisarmed = 0,  // no motor command accepted yet, or disabled by the host: outputs off
  kActive = 1,    // heartbeats arriving, commands followed
  kCommLost = 2,  // no valid heartbeat within the timeout: ramping to a stop
  kEstop = 3,     // e-stop input or e-stop command: outputs cut, latched
};

enum MotorCommandFlag : std::uint8_t {
  kCommandEnable = 1u << 0,       // drive; without it the MCU ramps to zero and disarms
  kCommandEstop = 1u << 1,        // stop at once and latch
  kCommandClearFaults = 1u << 2,  // release a latched e-stop (input must be released too)
};

enum MotorStateFlag : std::uint8_t {
  kStateEnabled = 1u << 0,
  kStateFailsafe = 1u << 1,  // comm-lost ramp in progress or done
  kStateEstop = 1u << 2,
};

enum MotorFaultBit : std::uint16_t {
  kFaultEncoder = 1u << 0,  // encoder frozen while driven hard, or counting implausibly fast
  kFaultCommLost = 1u << 5,
  kFaultEstop = 1u << 6,
};

enum ImuFlag : std::uint8_t {
  kImuAttitudeValid = 1u << 0,
  kImuReadError = 1u << 1,  // the last I2C transfer failed; values are the previous ones
};

enum NodeFault : std::uint16_t {
  kNodeFaultImuMissing = 1u << 0,  // WHO_AM_I did not answer 0x68 at start-up
  kNodeFaultImuRead = 1u << 1,
  kNodeFaultRanger = 1u << 2,  // at least one ranger reports kFault
  kNodeFaultEstopInput = 1u << 3,
  kNodeFaultVersion = 1u << 4,  // the host's hello asked for a version we do not speak
};

// MotorState current fields when the board cannot measure it.
inline constexpr std::int16_t kCurrentNotMeasured = -32768;

}  // namespace ge::proto
