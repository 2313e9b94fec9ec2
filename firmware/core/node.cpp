#include "firmware/core/node.hpp"

#include "firmware/core/fixed_math.hpp"

namespace ge::firmware {

using proto::FailsafeState;

Node::Node(const NodePeripherals& p, const BoardInfo& board) noexcept
    : p_(p),
      board_(board),
      link_(p.link),
      rangers_(p.trigger, p.capture),
      imu_(p.i2c),
      motors_(p.pwm, p.encoders) {
  config_.ranger.count = board_.ranger_count;
  config_.ranger.enabled_mask = static_cast<std::uint8_t>((1u << board_.ranger_count) - 1u);
}

void Node::start() noexcept {
  const std::uint32_t now = p_.clock.now_us();
  start_us_ = now;
  motors_.configure(config_.gains, board_.geometry);
  motors_.cut();
  rangers_.configure(config_.ranger, now);
  if (!imu_.init(board_.imu)) faults_ |= proto::kNodeFaultImuMissing;
  failsafe_.set_heartbeat_timeout_us(config_.heartbeat_timeout_us);
  next_tick_us_ = now + kTickUs;
  next_imu_us_ = now + kImuPeriodUs;
  next_motor_state_us_ = now + kMotorStatePeriodUs;
  next_status_us_ = now + kStatusPeriodUs;
  last_imu_us_ = now;
  // Unsolicited: a host that sees a Hello it did not ask for knows the MCU restarted.
  send_hello();
  send_status(now);
}

void Node::send_hello() noexcept {
  proto::Hello h;
  h.protocol_version = proto::kProtocolVersion;
  h.min_protocol_version = proto::kMinProtocolVersion;
  h.role = static_cast<std::uint8_t>(proto::Role::kMcu);
  h.ranger_count = board_.ranger_count;
  h.build_id = board_.build_id;
  link_.send(h);
}

void Node::on_hello(const proto::Hello& m) noexcept {
  // A hello starts a new session: whatever the previous host did no longer counts.
  agreed_ = m.min_protocol_version <= proto::kProtocolVersion &&
            proto::kProtocolVersion <= m.protocol_version &&
            m.role == static_cast<std::uint8_t>(proto::Role::kHost);
  if (agreed_)
    faults_ &= static_cast<std::uint16_t>(~proto::kNodeFaultVersion);
  else
    faults_ |= proto::kNodeFaultVersion;
  have_cmd_seq_ = false;
  have_hb_seq_ = false;
  target_left_mm_s_ = 0;
  target_right_mm_s_ = 0;
  failsafe_.disarm();
  send_hello();
  send_status(p_.clock.now_us());
}

void Node::on_heartbeat(const proto::Heartbeat& m, std::uint32_t now_us) noexcept {
  // Valid only within an agreed session and newer than the last one (a replayed or
  // duplicated heartbeat must not keep a dead host's robot moving).
  if (!agreed_ || (have_hb_seq_ && static_cast<std::int32_t>(m.seq - last_hb_seq_) <= 0)) {
    ++link_.stats().rejected_commands;
    return;
  }
  have_hb_seq_ = true;
  last_hb_seq_ = m.seq;
  failsafe_.on_heartbeat(now_us);
}

void Node::on_motor_command(const proto::MotorCommand& m, std::uint32_t now_us) noexcept {
  // Stopping is never refused: an e-stop bit in any well-formed frame is obeyed.
  if ((m.flags & proto::kCommandEstop) != 0) {
    failsafe_.request_estop();
    motors_.cut();
    return;
  }
  const bool stale = have_cmd_seq_ && static_cast<std::int16_t>(m.seq - last_cmd_seq_) <= 0;
  const bool out_of_limits =
      m.left_mm_s > config_.max_speed_mm_s || m.left_mm_s < -config_.max_speed_mm_s ||
      m.right_mm_s > config_.max_speed_mm_s || m.right_mm_s < -config_.max_speed_mm_s;
  if (!agreed_ || stale || out_of_limits || (m.flags & ~0x07u) != 0) {
    ++link_.stats().rejected_commands;
    return;
  }
  have_cmd_seq_ = true;
  last_cmd_seq_ = m.seq;
  if ((m.flags & proto::kCommandClearFaults) != 0) {
    motors_.clear_faults();
    if (!failsafe_.clear_estop(p_.estop.active())) ++link_.stats().rejected_commands;
  }
  const bool enable = (m.flags & proto::kCommandEnable) != 0;
  failsafe_.request_enable(enable, now_us);
  target_left_mm_s_ = enable ? m.left_mm_s : 0;
  target_right_mm_s_ = enable ? m.right_mm_s : 0;
}

void Node::on_config(const proto::Config& m, std::uint32_t now_us) noexcept {
  NodeConfig next = config_;
  if (!agreed_ || apply_config(m, board_.ranger_count, next) != nullptr) {
    ++link_.stats().rejected_commands;
    return;
  }
  const bool ranger_changed = next.ranger.cycle_us != config_.ranger.cycle_us ||
                              next.ranger.echo_timeout_us != config_.ranger.echo_timeout_us ||
                              next.ranger.enabled_mask != config_.ranger.enabled_mask;
  config_ = next;
  motors_.configure(config_.gains, board_.geometry);
  failsafe_.set_heartbeat_timeout_us(config_.heartbeat_timeout_us);
  if (ranger_changed) rangers_.configure(config_.ranger, now_us);
  send_status(now_us);
}

void Node::on_frame(const proto::Frame& f, std::uint32_t now_us) noexcept {
  switch (f.type) {
    case proto::MessageType::kHello: {
      proto::Hello m;
      if (decode_message(f, m)) on_hello(m);
      break;
    }
    case proto::MessageType::kHeartbeat: {
      proto::Heartbeat m;
      if (decode_message(f, m)) on_heartbeat(m, now_us);
      break;
    }
    case proto::MessageType::kMotorCommand: {
      proto::MotorCommand m;
      if (decode_message(f, m)) on_motor_command(m, now_us);
      break;
    }
    case proto::MessageType::kConfig: {
      proto::Config m;
      if (decode_message(f, m)) on_config(m, now_us);
      break;
    }
    default:
      // A report type sent to the MCU: well-formed, but not ours to act on.
      ++link_.stats().rejected_commands;
      break;
  }
}

void Node::control_tick(std::uint32_t now_us) noexcept {
  const bool estop_in = p_.estop.active();
  if (estop_in)
    faults_ |= proto::kNodeFaultEstopInput;
  else
    faults_ &= static_cast<std::uint16_t>(~proto::kNodeFaultEstopInput);
  switch (failsafe_.update(now_us, estop_in)) {
    case FailsafeState::kActive:
      motors_.tick(target_left_mm_s_, target_right_mm_s_, config_.max_accel_mm_s2, true);
      break;
    case FailsafeState::kDisarmed:
    case FailsafeState::kCommLost:
      target_left_mm_s_ = 0;
      target_right_mm_s_ = 0;
      // Ramp down under control, then release the outputs once at rest.
      motors_.tick(0, 0, config_.failsafe_decel_mm_s2, !motors_.stopped());
      break;
    case FailsafeState::kEstop:
      target_left_mm_s_ = 0;
      target_right_mm_s_ = 0;
      motors_.cut();
      motors_.tick(0, 0, config_.failsafe_decel_mm_s2, false);  // keeps the encoders counted
      break;
  }
}

void Node::sample_imu(std::uint32_t now_us) noexcept {
  if (!imu_.present()) return;
  ImuSampleFixed s;
  imu_error_ = !imu_.read(s);
  if (imu_error_) {
    faults_ |= proto::kNodeFaultImuRead;
    return;
  }
  faults_ &= static_cast<std::uint16_t>(~proto::kNodeFaultImuRead);
  imu_sample_ = s;
  const auto dt = static_cast<std::uint32_t>(elapsed_us(now_us, last_imu_us_));
  last_imu_us_ = now_us;
  filter_.update(s.accel_mg[0], s.accel_mg[1], s.accel_mg[2], s.gyro_rad_s_q16[0],
                 s.gyro_rad_s_q16[1], dt);
  if (++imu_samples_ < config_.imu_report_div) return;
  imu_samples_ = 0;
  proto::ImuReport r;
  r.stamp_us = now_us;
  r.roll_mrad = saturate_i16(q16_to_milli(filter_.attitude().roll_q16));
  r.pitch_mrad = saturate_i16(q16_to_milli(filter_.attitude().pitch_q16));
  r.accel_x_mg = saturate_i16(s.accel_mg[0]);
  r.accel_y_mg = saturate_i16(s.accel_mg[1]);
  r.accel_z_mg = saturate_i16(s.accel_mg[2]);
  r.temperature_cdeg = saturate_i16(s.temperature_cdeg);
  r.gyro_x_mrad_s = saturate_i16(s.gyro_mrad_s[0]);
  r.gyro_y_mrad_s = saturate_i16(s.gyro_mrad_s[1]);
  r.gyro_z_mrad_s = saturate_i16(s.gyro_mrad_s[2]);
  r.flags = static_cast<std::uint8_t>((filter_.valid() ? proto::kImuAttitudeValid : 0) |
                                      (imu_error_ ? proto::kImuReadError : 0));
  link_.send(r);
}

void Node::send_status(std::uint32_t now_us) noexcept {
  const proto::LinkStats& s = link_.stats();
  proto::Status m;
  m.uptime_ms = static_cast<std::uint32_t>(now_us - start_us_) / 1000;
  m.reset_cause = static_cast<std::uint8_t>(board_.reset_cause);
  m.failsafe = static_cast<std::uint8_t>(failsafe_.state());
  m.faults = faults_;
  m.rx_frames_ok = s.frames_ok;
  m.crc_errors = proto::saturate_u16(s.crc_errors);
  m.cobs_errors = proto::saturate_u16(s.cobs_errors);
  m.oversized_frames = proto::saturate_u16(s.oversized_frames);
  m.wrong_version = proto::saturate_u16(s.wrong_version);
  m.sequence_gaps = proto::saturate_u16(s.sequence_gaps);
  m.rejected_commands = proto::saturate_u16(s.rejected_commands);
  m.bad_length = proto::saturate_u16(s.bad_length);
  m.unknown_type = proto::saturate_u16(s.unknown_type);
  m.tx_dropped = proto::saturate_u16(s.tx_dropped);
  m.heartbeat_timeouts = proto::saturate_u16(failsafe_.timeouts());
  m.config_seq = config_.seq;
  m.rx_overruns = proto::saturate_u16(s.rx_overruns);
  link_.send(m);
}

void Node::send_motor_state(std::uint32_t now_us) noexcept {
  proto::MotorState m;
  m.stamp_us = now_us;
  m.left_velocity_mm_s = saturate_i16(motors_.velocity_mm_s(Side::kLeft));
  m.right_velocity_mm_s = saturate_i16(motors_.velocity_mm_s(Side::kRight));
  m.left_encoder_counts = motors_.encoder_counts(Side::kLeft);
  m.right_encoder_counts = motors_.encoder_counts(Side::kRight);
  m.left_current_ma = proto::kCurrentNotMeasured;
  m.right_current_ma = proto::kCurrentNotMeasured;
  const FailsafeState st = failsafe_.state();
  std::uint16_t faults = 0;
  if (st == FailsafeState::kCommLost) faults |= proto::kFaultCommLost;
  if (st == FailsafeState::kEstop) faults |= proto::kFaultEstop;
  m.left_faults = static_cast<std::uint16_t>(faults | motors_.faults(Side::kLeft));
  m.right_faults = static_cast<std::uint16_t>(faults | motors_.faults(Side::kRight));
  m.applied_seq = last_cmd_seq_;
  m.flags = static_cast<std::uint8_t>((st == FailsafeState::kActive ? proto::kStateEnabled : 0) |
                                      (st == FailsafeState::kCommLost ? proto::kStateFailsafe : 0) |
                                      (st == FailsafeState::kEstop ? proto::kStateEstop : 0));
  m.left_duty_q15 = motors_.duty_q15(Side::kLeft);
  m.right_duty_q15 = motors_.duty_q15(Side::kRight);
  link_.send(m);
}

void Node::send_ranges(std::uint32_t now_us) noexcept {
  proto::RangeReport r;
  r.stamp_us = now_us;
  r.cycle = rangers_.cycle_count();
  const auto readings = rangers_.readings();
  r.count = static_cast<std::uint8_t>(readings.size());
  bool fault = false;
  for (std::size_t i = 0; i < readings.size(); ++i) {
    r.rangers[i].range_mm = readings[i].range_mm;
    r.rangers[i].status = static_cast<std::uint8_t>(readings[i].status);
    r.rangers[i].stamp_us = readings[i].stamp_us;
    fault = fault || readings[i].status == proto::RangeStatus::kFault;
  }
  if (fault)
    faults_ |= proto::kNodeFaultRanger;
  else
    faults_ &= static_cast<std::uint16_t>(~proto::kNodeFaultRanger);
  link_.send(r);
}

void Node::poll() noexcept {
  std::uint32_t now = p_.clock.now_us();
  link_.poll([this, now](const proto::Frame& f) { on_frame(f, now); });

  // Catch up missed ticks one by one (the loop must see every tick's encoder delta), but
  // never more than 10: after a long stall, restart the grid instead of spinning.
  int ticks = 0;
  while (elapsed_us(now, next_tick_us_) >= 0) {
    control_tick(next_tick_us_);
    next_tick_us_ += kTickUs;
    if (++ticks == 10) {
      next_tick_us_ = now + kTickUs;
      break;
    }
  }
  rangers_.update(now);
  if (rangers_.take_cycle_complete()) send_ranges(now);
  if (elapsed_us(now, next_imu_us_) >= 0) {
    next_imu_us_ += kImuPeriodUs;
    sample_imu(now);
  }
  if (elapsed_us(now, next_motor_state_us_) >= 0) {
    next_motor_state_us_ += kMotorStatePeriodUs;
    send_motor_state(now);
  }
  if (elapsed_us(now, next_status_us_) >= 0) {
    next_status_us_ += kStatusPeriodUs;
    send_status(now);
  }
}

}  // namespace ge::firmware
