#pragma once
// Motor controller for a differential or tracked base: one velocity per side.

#include <array>
#include <cstdint>

#include "host/core/clock.hpp"
#include "host/core/result.hpp"

namespace ge::hal {

enum class Side : std::uint8_t { kLeft = 0, kRight = 1 };

// Fault bits, per side. A controller maps its own fault codes onto these and keeps the
// raw code in MotorState::raw_fault.
enum MotorFault : std::uint32_t {
  kMotorFaultNone = 0,
  kMotorFaultOverCurrent = 1u << 0,
  kMotorFaultOverVoltage = 1u << 1,
  kMotorFaultUnderVoltage = 1u << 2,
  kMotorFaultOverTemperature = 1u << 3,
  kMotorFaultEncoder = 1u << 4,
  kMotorFaultCommLost = 1u << 5,  // heartbeat or link lost
  kMotorFaultEstop = 1u << 6,     // stopped by an e-stop
  kMotorFaultOther = 1u << 31,
};

struct MotorCommand {
  std::int32_t left_mm_s = 0;  // track or wheel surface speed, forward positive
  std::int32_t right_mm_s = 0;
};

struct MotorState {
  core::Nanos stamp_ns = 0;
  std::array<std::int32_t, 2> velocity_mm_s{};   // measured, indexed by Side
  std::array<std::int64_t, 2> encoder_counts{};  // accumulated position
  std::array<std::uint32_t, 2> faults{};         // MotorFault bits
  std::array<std::uint32_t, 2> raw_fault{};      // the controller's own fault code
  bool enabled = false;
};

class MotorController {
 public:
  virtual ~MotorController() = default;
  [[nodiscard]] virtual core::Status enable() = 0;
  // Ramps to zero and releases the motors.
  [[nodiscard]] virtual core::Status disable() noexcept = 0;
  // Real-time path. Errors: kStopped (not enabled or e-stopped), kDeviceFault, kTimeout,
  // kDisconnected.
  [[nodiscard]] virtual core::Status set_velocity(const MotorCommand& cmd) noexcept = 0;
  // Stops at once, without a ramp; enable() is needed afterwards.
  [[nodiscard]] virtual core::Status estop() noexcept = 0;
  [[nodiscard]] virtual core::Status clear_faults() = 0;
  [[nodiscard]] virtual core::Result<MotorState> state() noexcept = 0;
};

}  // namespace ge::hal
