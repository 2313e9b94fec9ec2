#pragma once
// The node's run-time configuration (what proto::Config carries), its defaults, and the
// limits a Config from the host must respect to be accepted. A refused Config changes
// nothing and is counted in rejected_commands.

#include <cstdint>

#include "firmware/core/ranger_scheduler.hpp"
#include "firmware/core/speed_loop.hpp"
#include "proto/generated/messages.hpp"

namespace ge::firmware {

struct NodeLimits {
  static constexpr std::int32_t kMaxKpQ16 = 1000 * 65536;
  static constexpr std::int32_t kMaxKiQ16 = 20000 * 65536;
  static constexpr std::uint16_t kAbsMaxSpeedMmS = 3000;
  static constexpr std::uint16_t kMinAccelMmS2 = 100;
  static constexpr std::uint16_t kMaxAccelMmS2 = 20000;
  static constexpr std::uint16_t kMinHeartbeatTimeoutMs = 20;
  // The failsafe can be made stricter than 100 ms, never looser (issue 7).
  static constexpr std::uint16_t kMaxHeartbeatTimeoutMs = 100;
  static constexpr std::uint16_t kMinEchoTimeoutUs = 1000;
  static constexpr std::uint16_t kMaxEchoTimeoutUs = 38000;
  static constexpr std::uint16_t kMinDecelMmS2 = 500;
};

struct NodeConfig {
  SpeedLoopGains gains{};
  std::int32_t max_speed_mm_s = 1000;
  std::int32_t max_accel_mm_s2 = 1500;
  std::int32_t failsafe_decel_mm_s2 = 3000;
  std::uint32_t heartbeat_timeout_us = 100'000;
  std::uint8_t imu_report_div = 1;  // every 100 Hz sample
  RangerConfig ranger{};
  std::uint16_t seq = 0;
};

// Checks c against NodeLimits and the board's ranger count. Returns the reason when c is
// refused, nullptr when it is accepted and written into out.
[[nodiscard]] const char* apply_config(const proto::Config& c, std::uint8_t ranger_count,
                                       NodeConfig& out) noexcept;

[[nodiscard]] proto::Config to_message(const NodeConfig& c) noexcept;

}  // namespace ge::firmware
