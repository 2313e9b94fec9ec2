#include "firmware/core/node_config.hpp"

namespace ge::firmware {

const char* apply_config(const proto::Config& c, std::uint8_t ranger_count,
                         NodeConfig& out) noexcept {
  using L = NodeLimits;
  if (c.kp_q16 < 0 || c.kp_q16 > L::kMaxKpQ16) return "kp out of range";
  if (c.ki_q16 < 0 || c.ki_q16 > L::kMaxKiQ16) return "ki out of range";
  if (c.max_speed_mm_s == 0 || c.max_speed_mm_s > L::kAbsMaxSpeedMmS)
    return "max speed out of range";
  if (c.max_accel_mm_s2 < L::kMinAccelMmS2 || c.max_accel_mm_s2 > L::kMaxAccelMmS2)
    return "max accel out of range";
  if (c.failsafe_decel_mm_s2 < L::kMinDecelMmS2 || c.failsafe_decel_mm_s2 > L::kMaxAccelMmS2)
    return "failsafe decel out of range";
  if (c.heartbeat_timeout_ms < L::kMinHeartbeatTimeoutMs ||
      c.heartbeat_timeout_ms > L::kMaxHeartbeatTimeoutMs)
    return "heartbeat timeout out of range";
  if (c.ranger_echo_timeout_us < L::kMinEchoTimeoutUs ||
      c.ranger_echo_timeout_us > L::kMaxEchoTimeoutUs)
    return "echo timeout out of range";
  // A measurement (rise allowance + echo) must end before the same ranger fires again.
  const RangerConfig defaults{};
  if (static_cast<std::uint32_t>(c.ranger_cycle_ms) * 1000 <
          c.ranger_echo_timeout_us + defaults.rise_timeout_us ||
      c.ranger_cycle_ms > 1000)
    return "ranger cycle too short for the echo time-out, or over 1 s";
  if ((c.ranger_mask >> ranger_count) != 0) return "ranger mask names a ranger the board lacks";
  if (c.imu_rate_div == 0 || c.imu_rate_div > 100) return "imu rate divider out of range";

  out.gains = {c.kp_q16, c.ki_q16};
  out.max_speed_mm_s = c.max_speed_mm_s;
  out.max_accel_mm_s2 = c.max_accel_mm_s2;
  out.failsafe_decel_mm_s2 = c.failsafe_decel_mm_s2;
  out.heartbeat_timeout_us = static_cast<std::uint32_t>(c.heartbeat_timeout_ms) * 1000;
  out.imu_report_div = c.imu_rate_div;
  out.ranger.count = ranger_count;
  out.ranger.cycle_us = static_cast<std::uint32_t>(c.ranger_cycle_ms) * 1000;
  out.ranger.echo_timeout_us = c.ranger_echo_timeout_us;
  out.ranger.enabled_mask = c.ranger_mask;
  out.seq = c.seq;
  return nullptr;
}

proto::Config to_message(const NodeConfig& c) noexcept {
  proto::Config m;
  m.kp_q16 = c.gains.kp_q16;
  m.ki_q16 = c.gains.ki_q16;
  m.max_speed_mm_s = static_cast<std::uint16_t>(c.max_speed_mm_s);
  m.max_accel_mm_s2 = static_cast<std::uint16_t>(c.max_accel_mm_s2);
  m.ranger_cycle_ms = static_cast<std::uint16_t>(c.ranger.cycle_us / 1000);
  m.ranger_echo_timeout_us = static_cast<std::uint16_t>(c.ranger.echo_timeout_us);
  m.ranger_mask = c.ranger.enabled_mask;
  m.imu_rate_div = c.imu_report_div;
  m.heartbeat_timeout_ms = static_cast<std::uint16_t>(c.heartbeat_timeout_us / 1000);
  m.failsafe_decel_mm_s2 = static_cast<std::uint16_t>(c.failsafe_decel_mm_s2);
  m.seq = c.seq;
  return m;
}

}  // namespace ge::firmware
