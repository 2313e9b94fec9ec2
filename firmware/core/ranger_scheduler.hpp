#pragma once
// HC-SR04 ranger scheduler. Each ranger is triggered once per cycle (60 ms: the datasheet's
// minimum measurement cycle, so a ranger never hears its own previous burst), and the
// rangers' triggers are staggered evenly across the cycle so that two bursts never leave
// at the same instant (less crosstalk; HMMR mounts four per track, platform description).
//
// Echo: the sensor raises its echo line ~0.5 ms after the trigger and holds it high for the
// round-trip time; with nothing in range it drops after ~38 ms. The edges are stamped by a
// timer capture (EchoCapture), so the main loop only has to call update() now and then.

#include <array>
#include <cstdint>
#include <span>

#include "firmware/core/peripherals.hpp"
#include "proto/enums.hpp"

namespace ge::firmware {

inline constexpr std::uint8_t kMaxRangers = 6;  // RangeReport carries 6

struct RangerConfig {
  std::uint8_t count = 4;
  std::uint32_t cycle_us = 60'000;
  std::uint32_t echo_timeout_us = 38'000;  // echo high longer than this: no echo
  std::uint32_t rise_timeout_us = 2'000;   // no rising edge by then: sensor absent or dead
  std::uint16_t min_range_mm = 20;         // HC-SR04: 2 cm
  std::uint16_t max_range_mm = 4'000;      // HC-SR04: 4 m
  std::uint8_t enabled_mask = 0x3F;
};

// Round trip at 343 m/s (20 degC): mm = us * 343 / 2000.
[[nodiscard]] constexpr std::uint32_t echo_us_to_mm(std::uint32_t width_us) noexcept {
  return static_cast<std::uint32_t>((static_cast<std::uint64_t>(width_us) * 343u + 1000u) / 2000u);
}

struct RangerReading {
  std::uint16_t range_mm = 0;
  proto::RangeStatus status = proto::RangeStatus::kNotYet;
  std::uint32_t stamp_us = 0;  // trigger time of the measurement
};

class RangerScheduler {
 public:
  RangerScheduler(RangerTrigger& trigger, EchoCapture& capture) noexcept
      : trigger_(trigger), capture_(capture) {}

  // Validated by the caller (node_config.hpp). Restarts the schedule at now_us.
  void configure(const RangerConfig& config, std::uint32_t now_us) noexcept;

  // Call at least every few hundred us: fires due triggers, consumes capture edges, ends
  // measurements that timed out.
  void update(std::uint32_t now_us) noexcept;

  // True once per completed cycle (every cycle_us): time to send a RangeReport.
  [[nodiscard]] bool take_cycle_complete() noexcept;
  [[nodiscard]] std::uint8_t cycle_count() const noexcept { return cycles_; }

  [[nodiscard]] std::span<const RangerReading> readings() const noexcept {
    return std::span<const RangerReading>(readings_).first(config_.count);
  }
  [[nodiscard]] std::uint32_t slot_us() const noexcept { return config_.cycle_us / config_.count; }

 private:
  enum class Phase : std::uint8_t { kIdle, kWaitRise, kWaitFall };
  struct Channel {
    Phase phase = Phase::kIdle;
    std::uint32_t trigger_us = 0;
    std::uint32_t rise_us = 0;
    std::uint32_t next_fire_us = 0;
  };

  void finish(std::uint8_t ch, proto::RangeStatus status, std::uint16_t range_mm) noexcept;
  void on_edge(std::uint8_t ch, const CaptureEdge& e) noexcept;

  RangerTrigger& trigger_;
  EchoCapture& capture_;
  RangerConfig config_{};
  std::array<Channel, kMaxRangers> channels_{};
  std::array<RangerReading, kMaxRangers> readings_{};
  std::uint32_t next_cycle_us_ = 0;
  std::uint8_t cycles_ = 0;
  bool cycle_complete_ = false;
};

}  // namespace ge::firmware
