#pragma once
// SimMotorController: the motor controller of the simulated base. The same enable /
// disable / e-stop state machine as MockMotorController (hal/mock/README.md), but the
// commands drive SimWorld's base (HMMR eq. 11 with slip, acceleration limits, collisions)
// and state() reports the track speeds and encoder counts the world integrates. A stalled
// base (pushing against an obstacle) reads zero speed while commanded, as a real stall does.
// Faults: command_faults() (every set_velocity; drop = Ok but never applied), state_faults()
// (every state(); drop = kWouldBlock, stuck = the last state with a fresh stamp).

#include <optional>

#include "hal/mock/fault_script.hpp"
#include "hal/motor_controller.hpp"
#include "hal/sim/sim_world.hpp"

namespace ge::hal::sim {

class SimMotorController final : public MotorController {
 public:
  explicit SimMotorController(SimWorld& world) noexcept : world_(world) {}

  [[nodiscard]] core::Status enable() override;
  [[nodiscard]] core::Status disable() noexcept override;
  [[nodiscard]] core::Status set_velocity(const MotorCommand& cmd) noexcept override;
  [[nodiscard]] core::Status estop() noexcept override;
  [[nodiscard]] core::Status clear_faults() override;
  [[nodiscard]] core::Result<MotorState> state() noexcept override;

  [[nodiscard]] bool enabled() const noexcept { return enabled_; }
  [[nodiscard]] MotorCommand last_command() const noexcept { return last_command_; }
  [[nodiscard]] mock::FaultScript& command_faults() noexcept { return command_faults_; }
  [[nodiscard]] mock::FaultScript& state_faults() noexcept { return state_faults_; }

 private:
  SimWorld& world_;
  bool enabled_ = false;
  bool estopped_ = false;
  MotorCommand last_command_{};
  mock::FaultScript command_faults_;
  mock::FaultScript state_faults_;
  std::optional<MotorState> delivered_;
};

}  // namespace ge::hal::sim
