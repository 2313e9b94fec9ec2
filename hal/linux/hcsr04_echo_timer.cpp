#include "hal/linux/hcsr04_echo_timer.hpp"

#include <cmath>

namespace ge::hal::hcsr04 {

double speed_of_sound_mm_per_us(double temperature_c) noexcept {
  return 331.3 * std::sqrt(1.0 + temperature_c / 273.15) / 1000.0;
}

std::uint32_t echo_width_to_mm(core::Nanos width_ns, double temperature_c) noexcept {
  if (width_ns <= 0) return 0;
  const double us = static_cast<double>(width_ns) / 1000.0;
  return static_cast<std::uint32_t>(
      std::lround(us * speed_of_sound_mm_per_us(temperature_c) / 2.0));
}

RangeReading EchoTimer::finish(RangeStatus status, std::uint32_t mm, core::Nanos stamp) noexcept {
  phase_ = Phase::kIdle;
  return RangeReading{mm, status, stamp};
}

std::optional<RangeReading> EchoTimer::on_trigger(core::Nanos trigger_ns, bool echo_high) noexcept {
  trigger_ns_ = trigger_ns;
  if (echo_high) return finish(RangeStatus::kFault, 0, trigger_ns);
  phase_ = Phase::kWaitRise;
  return std::nullopt;
}

std::optional<RangeReading> EchoTimer::on_edge(const EdgeEvent& e) noexcept {
  switch (phase_) {
    case Phase::kIdle: return std::nullopt;  // a stray edge between pings
    case Phase::kWaitRise:
      if (e.edge == Edge::kFalling) return finish(RangeStatus::kFault, 0, e.stamp_ns);
      rise_ns_ = e.stamp_ns;
      phase_ = Phase::kWaitFall;
      return std::nullopt;
    case Phase::kWaitFall: {
      if (e.edge == Edge::kRising) return std::nullopt;  // a lost falling edge: keep timing
      const core::Nanos width = e.stamp_ns - rise_ns_;
      if (width <= 0) return finish(RangeStatus::kFault, 0, e.stamp_ns);
      if (width >= limits_.no_echo_width_ns) return finish(RangeStatus::kNoEcho, 0, rise_ns_);
      const std::uint32_t mm = echo_width_to_mm(width, limits_.temperature_c);
      if (mm < limits_.min_mm) return finish(RangeStatus::kTooClose, mm, rise_ns_);
      if (mm > limits_.max_mm) return finish(RangeStatus::kNoEcho, 0, rise_ns_);
      return finish(RangeStatus::kValid, mm, rise_ns_);
    }
  }
  return std::nullopt;
}

core::Nanos EchoTimer::deadline_ns() const noexcept {
  return phase_ == Phase::kWaitRise ? trigger_ns_ + limits_.rise_timeout_ns
                                    : rise_ns_ + limits_.fall_timeout_ns;
}

std::optional<RangeReading> EchoTimer::on_timeout(core::Nanos now_ns) noexcept {
  if (phase_ == Phase::kIdle || now_ns < deadline_ns()) return std::nullopt;
  // No rise: nothing answered at all. No fall: the line is stuck high after the pulse.
  return finish(RangeStatus::kFault, 0, now_ns);
}

}  // namespace ge::hal::hcsr04
