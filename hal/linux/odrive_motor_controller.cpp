#include "hal/linux/odrive_motor_controller.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace ge::hal::linux_hal {

namespace {

using core::ErrorCode;
using core::make_error;
namespace od = ge::hal::odrive;

constexpr std::size_t kMaxFramesPerService = 256;  // bounds one service() call
constexpr core::Nanos kMaxRampStepNs = 100 * core::kNanosPerMilli;

}  // namespace

OdriveMotorController::OdriveMotorController(CanBus& bus, const core::Clock& clock,
                                             const OdriveConfig& config)
    : bus_(bus), clock_(clock), config_(config) {
  // Only our two nodes: everything else on a shared bus is filtered in the kernel.
  const std::array<CanFilter, 2> filters{
      CanFilter{config_.node_ids[0] << 5, 0x7E0, false},
      CanFilter{config_.node_ids[1] << 5, 0x7E0, false},
  };
  (void)bus_.set_filters(filters);  // a bus that cannot filter still delivers everything
  const core::Nanos now = clock_.now_ns();
  for (Axis& a : axes_) a.last_heartbeat_ns = now;  // the timeout counts from start-up
  last_command_ns_ = now;
}

double OdriveMotorController::mm_s_to_rev_s(Side side, double mm_s) const noexcept {
  const double rev_s =
      mm_s / (2.0 * std::numbers::pi * config_.wheel_radius_mm) * config_.gear_ratio;
  return config_.inverted[static_cast<std::size_t>(side)] ? -rev_s : rev_s;
}

double OdriveMotorController::rev_s_to_mm_s(Side side, double rev_s) const noexcept {
  const double mm_s =
      rev_s / config_.gear_ratio * (2.0 * std::numbers::pi * config_.wheel_radius_mm);
  return config_.inverted[static_cast<std::size_t>(side)] ? -mm_s : mm_s;
}

void OdriveMotorController::handle(const CanFrame& f) noexcept {
  if (f.extended) return;
  const std::uint32_t node = od::node_of(f.id);
  std::size_t i = 0;
  if (node == config_.node_ids[0]) {
    i = 0;
  } else if (node == config_.node_ids[1]) {
    i = 1;
  } else {
    return;
  }
  Axis& a = axes_[i];
  const auto cmd = static_cast<od::Cmd>(od::cmd_of(f.id));
  if (f.remote) return;  // our own requests echoed on a bus with loopback
  switch (cmd) {
    case od::Cmd::kHeartbeat:
      if (const auto hb = od::decode_heartbeat(f)) {
        if (hb->axis_error != 0 && a.heartbeat.axis_error == 0) ++counters_.axis_errors;
        a.heartbeat = *hb;
        a.heartbeat_seen = true;
        a.last_heartbeat_ns = clock_.now_ns();
        a.comm_lost = false;
        ++counters_.heartbeats;
      } else {
        ++counters_.bad_frames;
      }
      break;
    case od::Cmd::kGetEncoderEstimates:
      if (const auto e = od::decode_encoder_estimates(f)) {
        a.encoder = *e;
      } else {
        ++counters_.bad_frames;
      }
      break;
    case od::Cmd::kGetError:
      if (const auto e = od::decode_error_status(f)) {
        a.active_errors = e->active_errors;
      } else {
        ++counters_.bad_frames;
      }
      break;
    default: break;  // commands from another master, or messages we do not use
  }
}

void OdriveMotorController::check_heartbeats(core::Nanos now) noexcept {
  bool newly_lost = false;
  for (Axis& a : axes_) {
    if (!a.comm_lost && now - a.last_heartbeat_ns > config_.heartbeat_timeout_ns) {
      a.comm_lost = true;
      ++counters_.heartbeat_losses;
      newly_lost = true;
    }
  }
  if (newly_lost) command_stop();
}

void OdriveMotorController::service() noexcept {
  for (std::size_t n = 0; n < kMaxFramesPerService; ++n) {
    core::Result<CanFrame> r = bus_.receive(0);
    if (!r.ok()) break;
    handle(*r);
  }
  check_heartbeats(clock_.now_ns());
}

bool OdriveMotorController::axis_faulted(const Axis& a) const noexcept {
  return a.heartbeat.axis_error != 0 || a.active_errors != 0 ||
         a.heartbeat.axis_state != od::AxisState::kClosedLoopControl;
}

core::Status OdriveMotorController::send(const CanFrame& frame) noexcept {
  core::Status s = bus_.send(frame);
  if (!s.ok()) ++counters_.tx_errors;
  return s;
}

void OdriveMotorController::command_stop() noexcept {
  ++counters_.stops_commanded;
  for (std::size_t i = 0; i < 2; ++i) {
    axes_[i].command_mm_s = 0.0;
    (void)send(od::encode_set_input_vel(config_.node_ids[i], {0.0F, 0.0F}));
  }
}

core::Status OdriveMotorController::send_both_velocities() noexcept {
  for (std::size_t i = 0; i < 2; ++i) {
    const double rev_s = mm_s_to_rev_s(static_cast<Side>(i), axes_[i].command_mm_s);
    const core::Status s =
        send(od::encode_set_input_vel(config_.node_ids[i], {static_cast<float>(rev_s), 0.0F}));
    if (!s.ok()) return s;
  }
  return {};
}

core::Status OdriveMotorController::enable() {
  service();
  if (bus_.state() == CanBusState::kBusOff) {
    return make_error(ErrorCode::kDisconnected, "CAN bus-off: cannot enable the ODrives");
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const std::uint32_t node = config_.node_ids[i];
    axes_[i].command_mm_s = 0.0;
    const od::ControllerMode mode{od::ControlMode::kVelocity, od::InputMode::kVelRamp};
    for (const CanFrame& f :
         {od::encode_set_controller_mode(node, mode), od::encode_set_input_vel(node, {0.0F, 0.0F}),
          od::encode_set_axis_state(node, od::AxisState::kClosedLoopControl)}) {
      if (const core::Status s = send(f); !s.ok()) return s;
    }
    // The state request takes effect before the next heartbeat; forget the old one.
    axes_[i].heartbeat_seen = false;
  }
  const core::Nanos start = clock_.now_ns();
  // Bounded by count as well as by the clock, so a clock that does not move (a test's
  // ManualClock) cannot make this wait forever.
  const core::Nanos step = std::max<core::Nanos>(config_.poll_step_ns, core::kNanosPerMilli);
  const core::Nanos max_polls = config_.enable_timeout_ns / step + 1;
  for (core::Nanos n = 0; n < max_polls; ++n) {
    core::Result<CanFrame> r = bus_.receive(step);
    if (r.ok()) handle(*r);
    bool ready = true;
    for (std::size_t i = 0; i < 2; ++i) {
      const Axis& a = axes_[i];
      if (!a.heartbeat_seen) {
        ready = false;
        continue;
      }
      if (a.heartbeat.axis_error != 0 && a.heartbeat.axis_state == od::AxisState::kIdle) {
        std::snprintf(message_, sizeof message_,
                      "ODrive node %u refused closed loop: axis_error 0x%08x (clear_faults first)",
                      static_cast<unsigned>(config_.node_ids[i]),
                      static_cast<unsigned>(a.heartbeat.axis_error));
        return make_error(ErrorCode::kDeviceFault, message_);
      }
      if (a.heartbeat.axis_state != od::AxisState::kClosedLoopControl) ready = false;
    }
    if (ready) {
      enabled_ = true;
      estopped_ = false;
      last_command_ns_ = clock_.now_ns();
      for (Axis& a : axes_) a.active_errors = 0;
      return {};
    }
    if (clock_.now_ns() - start > config_.enable_timeout_ns) break;
  }
  const std::size_t missing = axes_[0].heartbeat_seen ? 1 : 0;
  std::snprintf(message_, sizeof message_,
                "ODrive node %u did not report closed-loop control in time (check power, "
                "motors.node_ids, CAN wiring and termination)",
                static_cast<unsigned>(config_.node_ids[missing]));
  return make_error(ErrorCode::kTimeout, message_);
}

core::Status OdriveMotorController::disable() noexcept {
  enabled_ = false;
  core::Status first{};
  for (std::size_t i = 0; i < 2; ++i) {
    axes_[i].command_mm_s = 0.0;
    const std::uint32_t node = config_.node_ids[i];
    for (const CanFrame& f : {od::encode_set_input_vel(node, {0.0F, 0.0F}),
                              od::encode_set_axis_state(node, od::AxisState::kIdle)}) {
      const core::Status s = send(f);
      if (!s.ok() && first.ok()) first = s;
    }
  }
  return first;
}

core::Status OdriveMotorController::estop() noexcept {
  enabled_ = false;
  estopped_ = true;
  core::Status first{};
  for (std::size_t i = 0; i < 2; ++i) {
    axes_[i].command_mm_s = 0.0;
    const core::Status s = send(od::encode_estop(config_.node_ids[i]));
    if (!s.ok() && first.ok()) first = s;
  }
  return first;
}

core::Status OdriveMotorController::clear_faults() {
  for (std::size_t i = 0; i < 2; ++i) {
    if (const core::Status s = send(od::encode_clear_errors(config_.node_ids[i])); !s.ok()) {
      return s;
    }
    axes_[i].active_errors = 0;
    axes_[i].heartbeat.axis_error = 0;  // the next heartbeat confirms or re-reports it
  }
  return {};
}

core::Status OdriveMotorController::set_velocity(const MotorCommand& cmd) noexcept {
  service();
  if (estopped_) return make_error(ErrorCode::kStopped, "ODrives e-stopped: enable() to resume");
  if (!enabled_) return make_error(ErrorCode::kStopped, "ODrives not enabled");
  if (bus_.state() == CanBusState::kBusOff) {
    return make_error(ErrorCode::kDisconnected, "CAN bus-off: ODrive commands cannot be sent");
  }
  for (std::size_t i = 0; i < 2; ++i) {
    if (axes_[i].comm_lost) {
      std::snprintf(message_, sizeof message_,
                    "ODrive node %u heartbeat lost: both sides commanded to stop",
                    static_cast<unsigned>(config_.node_ids[i]));
      return make_error(ErrorCode::kTimeout, message_);
    }
  }
  for (std::size_t i = 0; i < 2; ++i) {
    if (axis_faulted(axes_[i])) {
      if (axes_[0].command_mm_s != 0.0 || axes_[1].command_mm_s != 0.0) command_stop();
      std::snprintf(message_, sizeof message_,
                    "ODrive node %u in error (axis_error 0x%08x, state %u): stopped; "
                    "clear_faults() and enable()",
                    static_cast<unsigned>(config_.node_ids[i]),
                    static_cast<unsigned>(axes_[i].heartbeat.axis_error | axes_[i].active_errors),
                    static_cast<unsigned>(axes_[i].heartbeat.axis_state));
      return make_error(ErrorCode::kDeviceFault, message_);
    }
  }

  const core::Nanos now = clock_.now_ns();
  const double dt_s =
      static_cast<double>(std::clamp<core::Nanos>(now - last_command_ns_, 0, kMaxRampStepNs)) /
      static_cast<double>(core::kNanosPerSecond);
  last_command_ns_ = now;
  const double vmax = config_.max_speed_mm_s;
  const std::array<double, 2> target{std::clamp<double>(cmd.left_mm_s, -vmax, vmax),
                                     std::clamp<double>(cmd.right_mm_s, -vmax, vmax)};
  for (std::size_t i = 0; i < 2; ++i) {
    double& v = axes_[i].command_mm_s;
    // Speeding up (away from zero) is limited by accel, slowing down by decel.
    const bool speeding_up = std::abs(target[i]) > std::abs(v) && target[i] * v >= 0.0;
    const double limit = (speeding_up ? config_.max_accel_mm_s2 : config_.max_decel_mm_s2) * dt_s;
    v += std::clamp(target[i] - v, -limit, limit);
  }
  return send_both_velocities();
}

core::Result<MotorState> OdriveMotorController::state() noexcept {
  service();
  MotorState s;
  s.stamp_ns = clock_.now_ns();
  bool all_closed_loop = true;
  for (std::size_t i = 0; i < 2; ++i) {
    const Axis& a = axes_[i];
    const auto side = static_cast<Side>(i);
    s.velocity_mm_s[i] =
        static_cast<std::int32_t>(std::lround(rev_s_to_mm_s(side, a.encoder.vel_rev_s)));
    const double turns = config_.inverted[i] ? -a.encoder.pos_rev : a.encoder.pos_rev;
    s.encoder_counts[i] = std::llround(turns * config_.counts_per_rev);
    s.raw_fault[i] = a.heartbeat.axis_error | a.active_errors;
    s.faults[i] = od::to_motor_faults(s.raw_fault[i]);
    if (a.comm_lost) s.faults[i] |= kMotorFaultCommLost;
    if (estopped_) s.faults[i] |= kMotorFaultEstop;
    if (enabled_ && a.heartbeat.axis_state != od::AxisState::kClosedLoopControl && !a.comm_lost &&
        s.faults[i] == kMotorFaultNone) {
      s.faults[i] |= kMotorFaultOther;  // disarmed without saying why
    }
    if (a.heartbeat.axis_state != od::AxisState::kClosedLoopControl) all_closed_loop = false;
  }
  s.enabled = enabled_ && all_closed_loop;
  return s;
}

}  // namespace ge::hal::linux_hal
