#include "hal/mcu/mcu_link.hpp"

#include "proto/enums.hpp"

namespace ge::hal::mcu {

namespace {

static_assert(
    static_cast<int>(proto::RangeStatus::kNotYet) == static_cast<int>(RangeStatus::kNotYet) &&
        static_cast<int>(proto::RangeStatus::kFault) == static_cast<int>(RangeStatus::kFault) &&
        static_cast<int>(proto::RangeStatus::kValid) == static_cast<int>(RangeStatus::kValid),
    "proto::RangeStatus must mirror hal::RangeStatus");

core::Error err(core::ErrorCode c, const char* m) noexcept {
  return core::make_error(c, m);
}

}  // namespace

McuLink::McuLink(SerialPort& port, const core::Clock& clock, McuLinkConfig config) noexcept
    : port_(&port), clock_(clock), config_(config) {}

McuLink::McuLink(CanBus& bus, const core::Clock& clock, McuLinkConfig config) noexcept
    : can_(&bus), clock_(clock), config_(config) {}

template <typename M>
core::Status McuLink::send(const M& m) noexcept {
  if (can_ != nullptr) {
    // One message, several frames in order (proto/can_mapping.hpp); no seq byte on CAN.
    std::array<proto::CanPayloadFrame, proto::kMaxCanFramesPerMessage> frames{};
    const std::size_t k = proto::message_to_can(m, frames);
    for (std::size_t i = 0; i < k; ++i) {
      CanFrame f;
      f.id = frames[i].id;
      f.dlc = frames[i].dlc;
      f.data = frames[i].data;
      if (auto s = can_->send(f); !s) return s;
    }
    return {};
  }
  std::array<std::uint8_t, proto::kMaxWireFrameSize> wire{};
  const std::size_t n = proto::encode_message(m, tx_seq_++, wire);
  return port_->write(std::span<const std::uint8_t>(wire.data(), n));
}

core::Status McuLink::send_hello() noexcept {
  const proto::Hello hello{proto::kProtocolVersion, proto::kMinProtocolVersion,
                           static_cast<std::uint8_t>(proto::Role::kHost), 0, 0};
  return send(hello);
}

core::Status McuLink::receive(core::Nanos timeout_ns) noexcept {
  if (can_ != nullptr) {
    // Bounded: at most 256 frames per call (a full second of the node's reports).
    for (int i = 0; i < 256; ++i) {
      auto r = can_->receive(i == 0 ? timeout_ns : 0);
      if (!r.ok()) {
        if (r.error().code == core::ErrorCode::kWouldBlock) return {};
        return r.error();
      }
      const CanFrame& cf = r.value();
      if (cf.extended || cf.remote || cf.dlc > 8) continue;  // not the node's traffic
      proto::Frame f;
      if (can_rx_.push(static_cast<std::uint16_t>(cf.id), cf.dlc, cf.data, f)) {
        ++decoder_.stats().frames_ok;
        on_frame(f, clock_.now_ns());
      }
    }
    return {};
  }
  std::array<std::uint8_t, 256> buf{};
  for (int i = 0; i < 64; ++i) {  // bounded: at most 16 KiB per call
    auto r = port_->read(buf, i == 0 ? timeout_ns : 0);
    if (!r.ok()) {
      if (r.error().code == core::ErrorCode::kWouldBlock) return {};
      return r.error();
    }
    const core::Nanos now = clock_.now_ns();
    std::span<const std::uint8_t> in(buf.data(), r.value());
    while (!in.empty()) {
      proto::Frame f;
      const auto step = decoder_.feed(in, f);
      in = in.subspan(step.consumed);
      if (step.frame_ended && step.error == proto::FrameError::kNone) on_frame(f, now);
    }
  }
  return {};
}

core::Status McuLink::begin_connect() noexcept {
  agreed_ = false;
  refused_ = false;
  hello_ok_ = false;
  enabled_ = false;
  status_.reset();
  if (port_ != nullptr) {
    port_->flush_input();
    decoder_.reset();
  } else {
    for (int i = 0; i < 256 && can_->receive(0).ok(); ++i) {
    }
  }
  return send_hello();
}

core::Status McuLink::connect(core::Nanos timeout_ns) noexcept {
  if (auto s = begin_connect(); !s) return s;
  const core::Nanos deadline = clock_.now_ns() + timeout_ns;
  core::Nanos resend = clock_.now_ns() + 100 * core::kNanosPerMilli;
  while (!agreed_ && !refused_ && clock_.now_ns() < deadline) {
    if (auto s = receive(5 * core::kNanosPerMilli); !s) return s;
    const core::Nanos now = clock_.now_ns();
    if (!agreed_ && now >= resend) {  // the MCU may have been booting: ask again
      if (auto s = send_hello(); !s) return s;
      resend = now + 100 * core::kNanosPerMilli;
    }
  }
  if (refused_)
    return err(core::ErrorCode::kNotSupported,
               "MCU speaks no protocol version this host accepts: update the firmware or host");
  if (!agreed_)
    return err(
        core::ErrorCode::kTimeout,
        "no Hello from the MCU: check the serial device or CAN bus, baud rate and MCU power");
  next_heartbeat_ns_ = clock_.now_ns();
  service();
  return {};
}

void McuLink::on_status(const proto::Status& m, core::Nanos now) noexcept {
  if (agreed_ && status_ && m.rx_frames_ok < status_->rx_frames_ok) {
    // The MCU's receive counter went back: it restarted and forgot the session. Its
    // failsafe holds the motors disarmed; the owner must enable() again.
    ++mcu_restarts_;
    agreed_ = false;
    hello_ok_ = false;
    enabled_ = false;
    (void)send_hello();
  } else if (!agreed_ && hello_ok_ && m.rx_frames_ok >= 1) {
    // The Status that follows the MCU's answer to a Hello counts that Hello; the one sent
    // at boot counts nothing (the boot Hello proves no session).
    agreed_ = true;
    next_heartbeat_ns_ = now;
  }
  status_ = m;
}

void McuLink::on_frame(const proto::Frame& f, core::Nanos now) noexcept {
  last_rx_ns_ = now;
  switch (f.type) {
    case proto::MessageType::kHello: {
      proto::Hello h;
      if (!decode_message(f, h) || h.role != static_cast<std::uint8_t>(proto::Role::kMcu)) break;
      // While agreed, a Hello is the answer to a Hello sent again before the first answer
      // came (a slow link): a restart shows in the Status counters instead (on_status).
      if (agreed_) break;
      hello_ok_ = h.min_protocol_version <= proto::kProtocolVersion &&
                  proto::kProtocolVersion <= h.protocol_version;
      refused_ = !hello_ok_;
      ranger_count_ = h.ranger_count;
      break;
    }
    case proto::MessageType::kRangeReport: {
      proto::RangeReport m;
      if (decode_message(f, m)) {
        ranges_msg_ = m;
        ranges_rx_ns_ = now;
      }
      break;
    }
    case proto::MessageType::kImuReport: {
      proto::ImuReport m;
      if (decode_message(f, m)) {
        imu_msg_ = m;
        imu_rx_ns_ = now;
      }
      break;
    }
    case proto::MessageType::kMotorState: {
      proto::MotorState m;
      if (decode_message(f, m)) {
        motor_msg_ = m;
        motor_rx_ns_ = now;
        // The MCU stopped on its own (heartbeat time-out, e-stop), or has acted on our
        // latest command and is still not driving (it refused the enable, or timed out
        // and disarmed while our reports went unread): it stays disarmed until a new
        // enable(), so commands are refused here until the owner decides to drive again.
        const bool stopped = (m.flags & (proto::kStateFailsafe | proto::kStateEstop)) != 0;
        const bool idle = m.applied_seq == cmd_seq_ && (m.flags & proto::kStateEnabled) == 0;
        if (stopped || idle) enabled_ = false;
      }
      break;
    }
    case proto::MessageType::kStatus: {
      proto::Status m;
      if (decode_message(f, m)) on_status(m, now);
      break;
    }
    default:
      ++decoder_.stats().rejected_commands;  // host-bound types only
      break;
  }
}

void McuLink::service() noexcept {
  // A transport error is retried on the next call; if it persists the link goes silent and
  // the faces answer kDisconnected (check_live).
  (void)receive(0);
  const core::Nanos now = clock_.now_ns();
  if (agreed_ && now >= next_heartbeat_ns_) {
    next_heartbeat_ns_ = now + config_.heartbeat_period_ns;
    const proto::Heartbeat hb{++hb_seq_, static_cast<std::uint32_t>(now / core::kNanosPerMilli)};
    if (!send(hb)) ++decoder_.stats().tx_dropped;
  }
}

core::Status McuLink::check_live() const noexcept {
  if (!agreed_)
    return err(core::ErrorCode::kDisconnected, "MCU link not connected (call connect())");
  if (clock_.now_ns() - last_rx_ns_ > config_.stale_after_ns)
    return err(core::ErrorCode::kDisconnected, "MCU link silent for longer than stale_after_ns");
  return {};
}

core::Status McuLink::send_command(std::int16_t left, std::int16_t right,
                                   std::uint8_t flags) noexcept {
  const proto::MotorCommand m{++cmd_seq_, left, right, flags, 0};
  return send(m);
}

core::Status McuLink::Ranges::read(std::span<RangeReading> out) noexcept {
  l_.service();
  if (out.size() < l_.ranger_count_)
    return err(core::ErrorCode::kInvalidArgument, "range buffer smaller than count()");
  if (auto s = l_.check_live(); !s) return s;
  for (std::size_t i = 0; i < l_.ranger_count_; ++i) {
    RangeReading r;
    if (l_.ranges_msg_ && i < l_.ranges_msg_->count) {
      const auto& e = l_.ranges_msg_->rangers[i];
      r.range_mm = e.range_mm;
      r.status = e.status <= static_cast<std::uint8_t>(RangeStatus::kNotYet)
                     ? static_cast<RangeStatus>(e.status)
                     : RangeStatus::kFault;
      // The MCU stamps in its own microseconds: place the measurement relative to when the
      // report arrived (the serial delay, ~1 ms, is not corrected).
      const auto age_us = static_cast<std::int32_t>(l_.ranges_msg_->stamp_us - e.stamp_us);
      r.stamp_ns = l_.ranges_rx_ns_ - static_cast<core::Nanos>(age_us) * core::kNanosPerMicro;
    }
    out[i] = r;
  }
  return {};
}

core::Result<ImuSample> McuLink::ImuFace::read() noexcept {
  l_.service();
  if (auto s = l_.check_live(); !s) return s.error();
  if (!l_.imu_msg_) return err(core::ErrorCode::kWouldBlock, "no IMU report from the MCU yet");
  const proto::ImuReport& m = *l_.imu_msg_;
  if (m.flags & proto::kImuReadError)
    return err(core::ErrorCode::kBadData, "MCU reports an IMU read error");
  ImuSample s;
  s.stamp_ns = l_.imu_rx_ns_;
  // mg -> mm/s^2 (1 g = 9806.65 mm/s^2).
  const auto mm_s2 = [](std::int16_t mg) {
    return static_cast<std::int32_t>(mg * 980665 / 100000);
  };
  s.accel_mm_s2 = {mm_s2(m.accel_x_mg), mm_s2(m.accel_y_mg), mm_s2(m.accel_z_mg)};
  s.gyro_mrad_s = {m.gyro_x_mrad_s, m.gyro_y_mrad_s, m.gyro_z_mrad_s};
  s.roll_mrad = m.roll_mrad;
  s.pitch_mrad = m.pitch_mrad;
  s.attitude_valid = (m.flags & proto::kImuAttitudeValid) != 0;
  return s;
}

core::Status McuLink::Motors::enable() {
  l_.service();
  if (auto s = l_.check_live(); !s) return s;
  if (auto s = l_.send_command(0, 0, proto::kCommandEnable); !s) return s;
  l_.enabled_ = true;
  return {};
}

core::Status McuLink::Motors::disable() noexcept {
  l_.enabled_ = false;
  return l_.send_command(0, 0, 0);  // the MCU ramps to zero and releases
}

core::Status McuLink::Motors::set_velocity(const MotorCommand& cmd) noexcept {
  l_.service();
  if (!l_.enabled_) return err(core::ErrorCode::kStopped, "motors not enabled (call enable())");
  if (auto s = l_.check_live(); !s) return s;
  const std::int32_t lim = l_.config_.max_speed_mm_s;
  if (cmd.left_mm_s > lim || cmd.left_mm_s < -lim || cmd.right_mm_s > lim || cmd.right_mm_s < -lim)
    return err(core::ErrorCode::kOutOfRange, "motor command beyond max_speed_mm_s");
  return l_.send_command(static_cast<std::int16_t>(cmd.left_mm_s),
                         static_cast<std::int16_t>(cmd.right_mm_s), proto::kCommandEnable);
}

core::Status McuLink::Motors::estop() noexcept {
  l_.enabled_ = false;
  return l_.send_command(0, 0, proto::kCommandEstop);
}

core::Status McuLink::Motors::clear_faults() {
  l_.service();
  return l_.send_command(0, 0, proto::kCommandClearFaults);
}

core::Result<MotorState> McuLink::Motors::state() noexcept {
  l_.service();
  if (auto s = l_.check_live(); !s) return s.error();
  if (!l_.motor_msg_) return err(core::ErrorCode::kWouldBlock, "no motor state from the MCU yet");
  const proto::MotorState& m = *l_.motor_msg_;
  MotorState s;
  s.stamp_ns = l_.motor_rx_ns_;
  s.velocity_mm_s = {m.left_velocity_mm_s, m.right_velocity_mm_s};
  s.encoder_counts = {m.left_encoder_counts, m.right_encoder_counts};
  const auto map = [](std::uint16_t f) {
    std::uint32_t out = 0;
    if (f & proto::kFaultCommLost) out |= kMotorFaultCommLost;
    if (f & proto::kFaultEstop) out |= kMotorFaultEstop;
    if (f & proto::kFaultEncoder) out |= kMotorFaultEncoder;
    return out;
  };
  s.faults = {map(m.left_faults), map(m.right_faults)};
  s.raw_fault = {m.left_faults, m.right_faults};
  s.enabled = (m.flags & proto::kStateEnabled) != 0;
  return s;
}

}  // namespace ge::hal::mcu
