#pragma once
// ZlacMotorController: hal::MotorController for a ZLAC8015D dual-channel hub-motor driver on
// Modbus RTU (zlac8015d_registers.hpp, modbus_rtu_link.hpp).
//
// Velocity mode (0x200D = 3). mm/s of wheel surface becomes the target rpm
//   rpm = v_mm_s * 60 / (2 pi wheel_radius_mm)
// and the robot's accel/decel limits become the driver's own ramp times (0x2080..0x2083),
// so the ZLAC ramps on its own between commands. Any fault code, or a link error, makes the
// driver command 0 rpm on both channels (best effort while the link is down); a Modbus
// time-out, CRC error or exception is returned as kTimeout, kBadData or kDeviceFault with
// a named cause and counted (ModbusRtuLink::counters()). The link reopens by itself when
// the port comes back. Not thread-safe.

#include <array>
#include <cstdint>

#include "hal/linux/modbus_rtu_link.hpp"
#include "hal/linux/zlac8015d_registers.hpp"
#include "hal/motor_controller.hpp"

namespace ge::hal::linux_hal {

struct ZlacConfig {
  double wheel_radius_mm = 82.5;              // 6.5" hub wheel
  std::array<bool, 2> inverted{false, true};  // mirrored hub motors
  std::uint32_t max_speed_mm_s = 500;
  std::uint32_t max_accel_mm_s2 = 1000;
  std::uint32_t max_decel_mm_s2 = 2000;
};

struct ZlacCounters {
  std::uint64_t fault_reports = 0;  // state() reads that newly showed a fault code
  std::uint64_t stops_commanded = 0;
  std::uint64_t link_errors = 0;
};

class ZlacMotorController final : public MotorController {
 public:
  ZlacMotorController(ModbusRtuLink& link, const core::Clock& clock, const ZlacConfig& config);

  [[nodiscard]] core::Status enable() override;
  [[nodiscard]] core::Status disable() noexcept override;
  [[nodiscard]] core::Status set_velocity(const MotorCommand& cmd) noexcept override;
  [[nodiscard]] core::Status estop() noexcept override;
  [[nodiscard]] core::Status clear_faults() override;
  [[nodiscard]] core::Result<MotorState> state() noexcept override;

  [[nodiscard]] std::int32_t mm_s_to_rpm(Side side, double mm_s) const noexcept;
  [[nodiscard]] double rpm_to_mm_s(Side side, double rpm) const noexcept;
  [[nodiscard]] const ZlacCounters& counters() const noexcept { return counters_; }

 private:
  void command_stop() noexcept;
  [[nodiscard]] core::Status note(core::Status s) noexcept;

  ModbusRtuLink& link_;
  const core::Clock& clock_;
  ZlacConfig config_;
  bool enabled_ = false;
  bool estopped_ = false;
  std::array<std::uint16_t, 2> last_fault_{};
  ZlacCounters counters_;
};

}  // namespace ge::hal::linux_hal
