#pragma once
// OdriveMotorController: hal::MotorController for two ODrive axes (one per side) on a CAN
// bus, speaking CAN Simple (firmware 0.6, odrive_can_protocol.hpp).
//
// Each axis runs closed-loop velocity control (Set_Controller_Mode VELOCITY / VEL_RAMP).
// Commands are mm/s of track or wheel surface; Set_Input_Vel takes motor rev/s:
//   rev_s = v_mm_s / (2 pi wheel_radius_mm) * gear_ratio
// The host ramps the command itself with the robot's accel and (harder) decel limits, since
// the ODrive's vel_ramp_rate is one rate for both; set vel_ramp_rate on the ODrive at least
// as high as max_accel in rev/s^2 so that it does not dominate.
//
// Health: every axis must send its cyclic heartbeat (ODrive default 100 ms); none within
// heartbeat_timeout_ns is kMotorFaultCommLost. An axis that reports an error or leaves
// closed loop is kDeviceFault. On any fault both axes are commanded to 0 rev/s (a robot
// with one side driving spins). A heartbeat that comes back clears CommLost by itself; an
// axis that the ODrive disarmed (its watchdog, an error, an e-stop) needs clear_faults()
// and enable(). Works over any hal::CanBus; not thread-safe.

#include <array>
#include <cstdint>

#include "hal/can_bus.hpp"
#include "hal/linux/odrive_can_protocol.hpp"
#include "hal/motor_controller.hpp"
#include "host/core/clock.hpp"

namespace ge::hal::linux_hal {

struct OdriveConfig {
  std::array<std::uint32_t, 2> node_ids{0, 1};  // indexed by Side
  double wheel_radius_mm = 50.0;                // drive wheel or sprocket pitch radius
  double gear_ratio = 1.0;                      // motor turns per wheel turn
  std::array<bool, 2> inverted{false, true};    // mirrored motors: right side turns backwards
  double counts_per_rev = 8192.0;               // MotorState::encoder_counts per motor turn
  std::uint32_t max_speed_mm_s = 500;
  std::uint32_t max_accel_mm_s2 = 1000;
  std::uint32_t max_decel_mm_s2 = 2000;
  core::Nanos heartbeat_timeout_ns = 250 * core::kNanosPerMilli;
  core::Nanos enable_timeout_ns = 1 * core::kNanosPerSecond;
  core::Nanos poll_step_ns = 5 * core::kNanosPerMilli;  // receive wait inside enable()
};

struct OdriveCounters {
  std::uint64_t heartbeats = 0;
  std::uint64_t heartbeat_losses = 0;  // transitions into CommLost
  std::uint64_t axis_errors = 0;       // heartbeats that newly reported an error
  std::uint64_t bad_frames = 0;        // frames from our nodes that failed to decode
  std::uint64_t tx_errors = 0;
  std::uint64_t stops_commanded = 0;  // fault reactions: both axes sent 0 rev/s
};

class OdriveMotorController final : public MotorController {
 public:
  // Sets filters on bus for the two node ids. Start-up path.
  OdriveMotorController(CanBus& bus, const core::Clock& clock, const OdriveConfig& config);

  [[nodiscard]] core::Status enable() override;
  [[nodiscard]] core::Status disable() noexcept override;
  [[nodiscard]] core::Status set_velocity(const MotorCommand& cmd) noexcept override;
  [[nodiscard]] core::Status estop() noexcept override;
  [[nodiscard]] core::Status clear_faults() override;
  [[nodiscard]] core::Result<MotorState> state() noexcept override;

  // Reads every frame waiting on the bus (no wait) and checks heartbeat ages. The other calls
  // do this too; a control loop that only commands may call it to keep state fresh.
  void service() noexcept;

  [[nodiscard]] const OdriveCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] double mm_s_to_rev_s(Side side, double mm_s) const noexcept;
  [[nodiscard]] double rev_s_to_mm_s(Side side, double rev_s) const noexcept;

 private:
  struct Axis {
    odrive::Heartbeat heartbeat;
    bool heartbeat_seen = false;
    core::Nanos last_heartbeat_ns = 0;
    bool comm_lost = false;
    odrive::EncoderEstimates encoder;
    std::uint32_t active_errors = 0;  // from Get_Error replies
    double command_mm_s = 0.0;        // ramped command last sent
  };

  void handle(const CanFrame& frame) noexcept;
  void check_heartbeats(core::Nanos now) noexcept;
  void command_stop() noexcept;
  [[nodiscard]] core::Status send(const CanFrame& frame) noexcept;
  [[nodiscard]] core::Status send_both_velocities() noexcept;
  [[nodiscard]] bool axis_faulted(const Axis& a) const noexcept;

  CanBus& bus_;
  const core::Clock& clock_;
  OdriveConfig config_;
  std::array<Axis, 2> axes_{};
  bool enabled_ = false;
  bool estopped_ = false;
  core::Nanos last_command_ns_ = 0;
  OdriveCounters counters_;
  char message_[128] = {};  // owner-held text for errors that name a node
};

}  // namespace ge::hal::linux_hal
