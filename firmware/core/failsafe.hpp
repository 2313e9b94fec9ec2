#pragma once
// Failsafe state machine (proto::FailsafeState). The MCU stops the robot on its own when
// the host goes quiet: HMMR's MCUs keep driving the actuators while the SBC does vision
// over a link that can drop (HMMR, computing architecture and "limited wireless
// connectivity" in its abstract), so the link's loss must be the MCU's decision.
//
//   Disarmed --enable + fresh heartbeat--> Active --no valid heartbeat for timeout--> CommLost
//   CommLost --valid heartbeat--> Disarmed (a new enable command is needed to drive again)
//   any --e-stop input or e-stop command--> Estop (latched)
//   Estop --clear command while the input is released--> Disarmed
//
// The node ramps to zero in Disarmed and CommLost and cuts the outputs at once in Estop.

#include <cstdint>

#include "proto/enums.hpp"

namespace ge::firmware {

class Failsafe {
 public:
  explicit Failsafe(std::uint32_t heartbeat_timeout_us = 100'000) noexcept
      : timeout_us_(heartbeat_timeout_us) {}

  void set_heartbeat_timeout_us(std::uint32_t t) noexcept { timeout_us_ = t; }
  [[nodiscard]] std::uint32_t heartbeat_timeout_us() const noexcept { return timeout_us_; }

  void on_heartbeat(std::uint32_t now_us) noexcept;
  // The host asks to drive (true) or to stop and release (false).
  void request_enable(bool enable, std::uint32_t now_us) noexcept;
  void request_estop() noexcept { state_ = proto::FailsafeState::kEstop; }
  // Releases a latched e-stop; refused (false) while the input is still active.
  [[nodiscard]] bool clear_estop(bool estop_input_active) noexcept;
  // Back to Disarmed, e.g. when a new host session starts (a latched e-stop stays).
  void disarm() noexcept;

  // Evaluates the time-out and the e-stop input; call every tick before using state().
  proto::FailsafeState update(std::uint32_t now_us, bool estop_input_active) noexcept;

  [[nodiscard]] proto::FailsafeState state() const noexcept { return state_; }
  [[nodiscard]] bool heartbeat_fresh(std::uint32_t now_us) const noexcept;
  [[nodiscard]] std::uint32_t timeouts() const noexcept { return timeouts_; }

 private:
  std::uint32_t timeout_us_;
  std::uint32_t last_heartbeat_us_ = 0;
  bool have_heartbeat_ = false;
  proto::FailsafeState state_ = proto::FailsafeState::kDisarmed;
  std::uint32_t timeouts_ = 0;
};

}  // namespace ge::firmware
