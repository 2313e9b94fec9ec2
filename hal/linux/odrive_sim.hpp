#pragma once
// SimOdrive: simulated ODrive axes on the far end of a hal::CanBus, speaking CAN Simple
// (firmware 0.6) through the same codec the driver uses, so driver code runs unchanged
// against it (ArduPilot SITL style). For the hal and kernel tests and the simulator.
//
// Per axis: the 0.6 state machine (IDLE <-> CLOSED_LOOP_CONTROL; a request for closed loop
// with an active error is refused with procedure result DISARMED), velocity ramp in
// VEL_RAMP mode, position integrated from velocity, the input watchdog (no Set_Input_Vel
// within watchdog_timeout in closed loop: WATCHDOG_TIMER_EXPIRED, disarm), Estop
// (ESTOP_REQUESTED, disarm), Clear_Errors, cyclic heartbeat and encoder estimates, and
// replies to RTR requests. Fault knobs: inject_error() (disarms), set_silent() (the node
// stops talking and listening: unplugged or unpowered).
//
// Thread-safe: step() may run on its own thread while a test reads axes or injects faults.

#include <array>
#include <cstddef>
#include <cstdint>
#include <mutex>

#include "hal/can_bus.hpp"
#include "hal/linux/odrive_can_protocol.hpp"
#include "host/core/clock.hpp"

namespace ge::hal::linux_hal {

struct SimOdriveConfig {
  std::array<std::uint32_t, 2> node_ids{0, 1};
  core::Nanos heartbeat_period_ns = 100 * core::kNanosPerMilli;  // ODrive default
  core::Nanos encoder_period_ns = 10 * core::kNanosPerMilli;
  core::Nanos watchdog_timeout_ns = 0;  // 0: watchdog off (ODrive default)
  float vel_ramp_rate_rev_s2 = 50.0F;
};

struct SimOdriveAxis {
  std::uint32_t node_id = 0;
  odrive::AxisState state = odrive::AxisState::kIdle;
  odrive::ControllerMode mode{odrive::ControlMode::kVelocity, odrive::InputMode::kPassthrough};
  float input_vel_rev_s = 0.0F;
  float vel_rev_s = 0.0F;
  double pos_rev = 0.0;
  std::uint32_t active_errors = 0;
  std::uint32_t disarm_reason = 0;
  std::uint8_t procedure_result = 0;
  bool silent = false;
  std::uint64_t input_vel_count = 0;  // Set_Input_Vel frames received
  std::uint64_t estop_count = 0;
  std::uint64_t clear_errors_count = 0;
  core::Nanos last_input_ns = 0;
  core::Nanos next_heartbeat_ns = 0;
  core::Nanos next_encoder_ns = 0;
};

class SimOdrive {
 public:
  SimOdrive(CanBus& bus, const core::Clock& clock, const SimOdriveConfig& config);

  // Handles the frames that arrive within timeout_ns (the first one waited for, the rest
  // already queued), advances the axes to now and sends what is due.
  void step(core::Nanos timeout_ns) noexcept;

  // index 0 or 1 (config order). A copy, taken under the lock.
  [[nodiscard]] SimOdriveAxis axis(std::size_t index) const;
  // ORs ODriveError bits into the axis and disarms it, as the firmware does.
  void inject_error(std::size_t index, std::uint32_t odrive_errors);
  void set_silent(std::size_t index, bool silent);
  [[nodiscard]] std::uint64_t frames_received() const;

 private:
  void handle(const CanFrame& f, core::Nanos now) noexcept;
  void advance(core::Nanos now) noexcept;
  void disarm(SimOdriveAxis& a, std::uint32_t reason) noexcept;
  void send_heartbeat(const SimOdriveAxis& a) noexcept;
  void send_encoder(const SimOdriveAxis& a) noexcept;

  CanBus& bus_;
  const core::Clock& clock_;
  SimOdriveConfig config_;
  mutable std::mutex mutex_;
  std::array<SimOdriveAxis, 2> axes_{};
  core::Nanos last_step_ns_ = 0;
  std::uint64_t frames_received_ = 0;
};

}  // namespace ge::hal::linux_hal
