#include "hal/linux/odrive_sim.hpp"

#include <algorithm>
#include <cmath>

namespace ge::hal::linux_hal {

namespace {
namespace od = ge::hal::odrive;
constexpr std::size_t kMaxFramesPerStep = 256;
constexpr std::uint8_t kProcedureSuccess = 0;
constexpr std::uint8_t kProcedureDisarmed = 3;
}  // namespace

SimOdrive::SimOdrive(CanBus& bus, const core::Clock& clock, const SimOdriveConfig& config)
    : bus_(bus), clock_(clock), config_(config) {
  const core::Nanos now = clock_.now_ns();
  for (std::size_t i = 0; i < 2; ++i) {
    axes_[i].node_id = config_.node_ids[i];
    axes_[i].next_heartbeat_ns = now;
    axes_[i].next_encoder_ns = now;
  }
  last_step_ns_ = now;
}

void SimOdrive::disarm(SimOdriveAxis& a, std::uint32_t reason) noexcept {
  a.active_errors |= reason;
  a.disarm_reason = reason;
  a.state = od::AxisState::kIdle;
  a.input_vel_rev_s = 0.0F;
}

void SimOdrive::send_heartbeat(const SimOdriveAxis& a) noexcept {
  (void)bus_.send(
      od::encode_heartbeat(a.node_id, {a.active_errors, a.state, a.procedure_result, true}));
}

void SimOdrive::send_encoder(const SimOdriveAxis& a) noexcept {
  (void)bus_.send(
      od::encode_encoder_estimates(a.node_id, {static_cast<float>(a.pos_rev), a.vel_rev_s}));
}

void SimOdrive::handle(const CanFrame& f, core::Nanos now) noexcept {
  if (f.extended) return;
  SimOdriveAxis* found = nullptr;
  for (SimOdriveAxis& a : axes_) {
    if (a.node_id == od::node_of(f.id)) found = &a;
  }
  if (found == nullptr || found->silent) return;
  SimOdriveAxis& a = *found;
  const auto cmd = static_cast<od::Cmd>(od::cmd_of(f.id));
  if (f.remote) {
    if (cmd == od::Cmd::kGetEncoderEstimates) send_encoder(a);
    if (cmd == od::Cmd::kHeartbeat) send_heartbeat(a);
    if (cmd == od::Cmd::kGetError) {
      (void)bus_.send(od::encode_error_status(a.node_id, {a.active_errors, a.disarm_reason}));
    }
    return;
  }
  switch (cmd) {
    case od::Cmd::kEstop:
      ++a.estop_count;
      disarm(a, od::kErrEstopRequested);
      break;
    case od::Cmd::kClearErrors:
      ++a.clear_errors_count;
      a.active_errors = 0;
      a.disarm_reason = 0;
      break;
    case od::Cmd::kSetAxisState:
      if (const auto s = od::decode_set_axis_state(f)) {
        if (*s == od::AxisState::kClosedLoopControl) {
          if (a.active_errors != 0) {
            a.procedure_result = kProcedureDisarmed;  // refused: errors must be cleared
          } else {
            a.state = *s;
            a.procedure_result = kProcedureSuccess;
            a.last_input_ns = now;
          }
        } else if (*s == od::AxisState::kIdle) {
          a.state = *s;
          a.input_vel_rev_s = 0.0F;
        }
        send_heartbeat(a);  // the firmware reports the new state promptly
      }
      break;
    case od::Cmd::kSetControllerMode:
      if (const auto m = od::decode_set_controller_mode(f)) a.mode = *m;
      break;
    case od::Cmd::kSetInputVel:
      if (const auto v = od::decode_set_input_vel(f)) {
        ++a.input_vel_count;
        a.last_input_ns = now;
        if (a.state == od::AxisState::kClosedLoopControl) a.input_vel_rev_s = v->vel_rev_s;
      }
      break;
    default: break;
  }
}

void SimOdrive::advance(core::Nanos now) noexcept {
  const double dt_s = static_cast<double>(std::max<core::Nanos>(now - last_step_ns_, 0)) /
                      static_cast<double>(core::kNanosPerSecond);
  last_step_ns_ = now;
  for (SimOdriveAxis& a : axes_) {
    if (a.state == od::AxisState::kClosedLoopControl && config_.watchdog_timeout_ns > 0 &&
        now - a.last_input_ns > config_.watchdog_timeout_ns) {
      disarm(a, od::kErrWatchdogTimerExpired);
    }
    const float target = a.state == od::AxisState::kClosedLoopControl ? a.input_vel_rev_s : 0.0F;
    if (a.state != od::AxisState::kClosedLoopControl) {
      a.vel_rev_s = 0.0F;  // idle: the motor coasts; the sim stops it at once
    } else if (a.mode.input_mode == od::InputMode::kVelRamp) {
      const auto step = static_cast<float>(config_.vel_ramp_rate_rev_s2 * dt_s);
      a.vel_rev_s += std::clamp(target - a.vel_rev_s, -step, step);
    } else {
      a.vel_rev_s = target;
    }
    a.pos_rev += static_cast<double>(a.vel_rev_s) * dt_s;
    if (a.silent) continue;
    if (now >= a.next_heartbeat_ns) {
      send_heartbeat(a);
      a.next_heartbeat_ns = now + config_.heartbeat_period_ns;
    }
    if (config_.encoder_period_ns > 0 && now >= a.next_encoder_ns) {
      send_encoder(a);
      a.next_encoder_ns = now + config_.encoder_period_ns;
    }
  }
}

void SimOdrive::step(core::Nanos timeout_ns) noexcept {
  core::Result<CanFrame> first = bus_.receive(timeout_ns);  // wait outside the lock
  std::lock_guard lock(mutex_);
  const core::Nanos now = clock_.now_ns();
  if (first.ok()) {
    ++frames_received_;
    handle(*first, now);
    for (std::size_t n = 0; n < kMaxFramesPerStep; ++n) {
      core::Result<CanFrame> r = bus_.receive(0);
      if (!r.ok()) break;
      ++frames_received_;
      handle(*r, now);
    }
  }
  advance(now);
}

SimOdriveAxis SimOdrive::axis(std::size_t index) const {
  std::lock_guard lock(mutex_);
  return axes_.at(index);
}

void SimOdrive::inject_error(std::size_t index, std::uint32_t odrive_errors) {
  std::lock_guard lock(mutex_);
  disarm(axes_.at(index), odrive_errors);
}

void SimOdrive::set_silent(std::size_t index, bool silent) {
  std::lock_guard lock(mutex_);
  axes_.at(index).silent = silent;
  if (!silent) axes_.at(index).next_heartbeat_ns = clock_.now_ns();
}

std::uint64_t SimOdrive::frames_received() const {
  std::lock_guard lock(mutex_);
  return frames_received_;
}

}  // namespace ge::hal::linux_hal
