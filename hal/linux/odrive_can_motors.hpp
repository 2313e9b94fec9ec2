#pragma once
// OdriveCanMotors: the ODrive driver together with the SocketCAN bus it owns, so the
// composition root can hold one hal::MotorController for `motors.driver: odrive_can`.

#include <memory>
#include <string>

#include "hal/linux/odrive_motor_controller.hpp"
#include "hal/linux/socketcan_bus.hpp"

namespace ge::hal::linux_hal {

class OdriveCanMotors final : public MotorController {
 public:
  // Opens interface (start-up). The error of SocketCanBus::open, e.g. no such interface.
  [[nodiscard]] static core::Result<std::unique_ptr<OdriveCanMotors>> open(
      const std::string& interface, const core::Clock& clock, const OdriveConfig& config) {
    core::Result<SocketCanBus> bus = SocketCanBus::open(interface);
    if (!bus.ok()) return bus.error();
    return std::unique_ptr<OdriveCanMotors>(
        new OdriveCanMotors(std::move(bus).value(), clock, config));
  }

  [[nodiscard]] core::Status enable() override { return ctl_.enable(); }
  [[nodiscard]] core::Status disable() noexcept override { return ctl_.disable(); }
  [[nodiscard]] core::Status set_velocity(const MotorCommand& cmd) noexcept override {
    return ctl_.set_velocity(cmd);
  }
  [[nodiscard]] core::Status estop() noexcept override { return ctl_.estop(); }
  [[nodiscard]] core::Status clear_faults() override { return ctl_.clear_faults(); }
  [[nodiscard]] core::Result<MotorState> state() noexcept override { return ctl_.state(); }

  [[nodiscard]] OdriveMotorController& controller() noexcept { return ctl_; }
  [[nodiscard]] SocketCanBus& bus() noexcept { return bus_; }

 private:
  OdriveCanMotors(SocketCanBus bus, const core::Clock& clock, const OdriveConfig& config)
      : bus_(std::move(bus)), ctl_(bus_, clock, config) {}

  SocketCanBus bus_;  // declared before ctl_, which refers to it
  OdriveMotorController ctl_;
};

}  // namespace ge::hal::linux_hal
