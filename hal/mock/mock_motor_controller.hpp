#pragma once
// MockMotorController: the enable / disable / e-stop state machine of a real controller,
// with a recorded command and a measured velocity and encoder driven by the injected clock.
// Behaviour and knobs: README.md.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "hal/mock/fault_script.hpp"
#include "hal/motor_controller.hpp"

namespace ge::hal::mock {

struct MockMotorConfig {
  // 0: measured velocity equals the active command at once. > 0: measured velocity
  // follows it as a first-order lag with this time constant.
  core::Nanos time_constant_ns = 0;
  // Encoder resolution, counts per metre of track travel (1000: one count per mm).
  std::int64_t counts_per_m = 1000;
};

class MockMotorController final : public MotorController {
 public:
  explicit MockMotorController(const core::Clock& clock, MockMotorConfig config = {}) noexcept;

  [[nodiscard]] core::Status enable() override;
  [[nodiscard]] core::Status disable() noexcept override;
  [[nodiscard]] core::Status set_velocity(const MotorCommand& cmd) noexcept override;
  [[nodiscard]] core::Status estop() noexcept override;
  [[nodiscard]] core::Status clear_faults() override;
  [[nodiscard]] core::Result<MotorState> state() noexcept override;

  // Raises fault bits (MotorFault) on one side, as the controller would report them.
  void inject_fault(Side side, std::uint32_t fault_bits, std::uint32_t raw_code = 0) noexcept;

  // The last command the controller accepted, and how many it accepted (dropped ones and
  // rejected ones are not counted).
  [[nodiscard]] MotorCommand last_command() const noexcept { return last_command_; }
  [[nodiscard]] std::uint64_t command_count() const noexcept { return command_count_; }
  [[nodiscard]] bool enabled() const noexcept { return enabled_; }
  [[nodiscard]] bool estopped() const noexcept { return estopped_; }

  // Script for set_velocity(); its disconnect latch also fails enable(), disable(),
  // estop() and clear_faults() (which are not counted).
  [[nodiscard]] FaultScript& command_faults() noexcept { return command_faults_; }
  // Script for state(): every state() call counts.
  [[nodiscard]] FaultScript& state_faults() noexcept { return state_faults_; }

 private:
  // Brings velocity and encoder up to clock_.now_ns() under the target held so far.
  void advance() noexcept;
  [[nodiscard]] bool faulted() const noexcept;
  [[nodiscard]] double target_mm_s(std::size_t side) const noexcept;

  const core::Clock& clock_;
  MockMotorConfig config_;
  FaultScript command_faults_;
  FaultScript state_faults_;
  bool enabled_ = false;
  bool estopped_ = false;
  MotorCommand last_command_{};
  std::uint64_t command_count_ = 0;
  std::array<std::uint32_t, 2> faults_{};
  std::array<std::uint32_t, 2> raw_fault_{};
  // The model runs in double: it is a test double, not a fixed-point kernel, and the
  // exact exponential solution keeps it independent of how often state() is polled.
  std::array<double, 2> velocity_mm_s_{};
  std::array<double, 2> travel_mm_{};
  core::Nanos model_ns_;
  std::optional<MotorState> delivered_;  // replayed while stuck
};

}  // namespace ge::hal::mock
