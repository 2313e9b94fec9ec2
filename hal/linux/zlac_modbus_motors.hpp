#pragma once
// ZlacModbusMotors: the ZLAC8015D driver together with the Modbus RTU link it owns, so the
// composition root can hold one hal::MotorController for `motors.driver: zlac_modbus`.
// Part of ge_hal_modbus.

#include "hal/linux/modbus_rtu_link.hpp"
#include "hal/linux/zlac_motor_controller.hpp"

namespace ge::hal::linux_hal {

class ZlacModbusMotors final : public MotorController {
 public:
  ZlacModbusMotors(const core::Clock& clock, ModbusRtuConfig link, const ZlacConfig& config)
      : link_(clock, std::move(link)), ctl_(link_, clock, config) {}

  // Opens the serial port now (start-up), so a wrong path fails before the robot moves.
  [[nodiscard]] core::Status open() noexcept { return link_.open(); }

  [[nodiscard]] core::Status enable() override { return ctl_.enable(); }
  [[nodiscard]] core::Status disable() noexcept override { return ctl_.disable(); }
  [[nodiscard]] core::Status set_velocity(const MotorCommand& cmd) noexcept override {
    return ctl_.set_velocity(cmd);
  }
  [[nodiscard]] core::Status estop() noexcept override { return ctl_.estop(); }
  [[nodiscard]] core::Status clear_faults() override { return ctl_.clear_faults(); }
  [[nodiscard]] core::Result<MotorState> state() noexcept override { return ctl_.state(); }

 private:
  ModbusRtuLink link_;  // declared before ctl_, which refers to it
  ZlacMotorController ctl_;
};

}  // namespace ge::hal::linux_hal
