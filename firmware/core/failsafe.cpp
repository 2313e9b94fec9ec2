#include "firmware/core/failsafe.hpp"

#include "firmware/core/peripherals.hpp"

namespace ge::firmware {

using proto::FailsafeState;

bool Failsafe::heartbeat_fresh(std::uint32_t now_us) const noexcept {
  return have_heartbeat_ &&
         elapsed_us(now_us, last_heartbeat_us_) < static_cast<std::int32_t>(timeout_us_);
}

void Failsafe::on_heartbeat(std::uint32_t now_us) noexcept {
  last_heartbeat_us_ = now_us;
  have_heartbeat_ = true;
  if (state_ == FailsafeState::kCommLost) state_ = FailsafeState::kDisarmed;
}

void Failsafe::request_enable(bool enable, std::uint32_t now_us) noexcept {
  if (state_ == FailsafeState::kEstop || state_ == FailsafeState::kCommLost) return;
  if (!enable) {
    state_ = FailsafeState::kDisarmed;
  } else if (heartbeat_fresh(now_us)) {
    state_ = FailsafeState::kActive;
  }
}

bool Failsafe::clear_estop(bool estop_input_active) noexcept {
  if (state_ != FailsafeState::kEstop) return true;
  if (estop_input_active) return false;
  state_ = FailsafeState::kDisarmed;
  return true;
}

void Failsafe::disarm() noexcept {
  if (state_ != FailsafeState::kEstop) state_ = FailsafeState::kDisarmed;
  have_heartbeat_ = false;
}

FailsafeState Failsafe::update(std::uint32_t now_us, bool estop_input_active) noexcept {
  if (estop_input_active) {
    state_ = FailsafeState::kEstop;
  } else if (state_ == FailsafeState::kActive && !heartbeat_fresh(now_us)) {
    state_ = FailsafeState::kCommLost;
    ++timeouts_;
  }
  return state_;
}

}  // namespace ge::firmware
