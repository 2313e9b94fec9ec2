#include "firmware/core/ranger_scheduler.hpp"

namespace ge::firmware {

void RangerScheduler::configure(const RangerConfig& config, std::uint32_t now_us) noexcept {
  config_ = config;
  if (config_.count == 0 || config_.count > kMaxRangers) config_.count = kMaxRangers;
  const std::uint32_t slot = config_.cycle_us / config_.count;
  for (std::uint8_t i = 0; i < kMaxRangers; ++i) {
    channels_[i] = Channel{};
    channels_[i].next_fire_us = now_us + i * slot;
    readings_[i] = RangerReading{};
  }
  next_cycle_us_ = now_us + config_.cycle_us;
  cycle_complete_ = false;
}

void RangerScheduler::finish(std::uint8_t ch, proto::RangeStatus status,
                             std::uint16_t range_mm) noexcept {
  readings_[ch].status = status;
  readings_[ch].range_mm = range_mm;
  readings_[ch].stamp_us = channels_[ch].trigger_us;
  channels_[ch].phase = Phase::kIdle;
}

void RangerScheduler::on_edge(std::uint8_t ch, const CaptureEdge& e) noexcept {
  Channel& c = channels_[ch];
  // Edges outside a measurement (another ranger's echo coupling in, a bouncing line) are
  // ignored: only the rise after our trigger and the fall after that rise count.
  if (c.phase == Phase::kWaitRise && e.rising && elapsed_us(e.stamp_us, c.trigger_us) >= 0) {
    c.rise_us = e.stamp_us;
    c.phase = Phase::kWaitFall;
  } else if (c.phase == Phase::kWaitFall && !e.rising) {
    const std::int32_t width = elapsed_us(e.stamp_us, c.rise_us);
    if (width < 0) return;
    const auto w = static_cast<std::uint32_t>(width);
    const std::uint32_t mm = echo_us_to_mm(w);
    if (w >= config_.echo_timeout_us || mm > config_.max_range_mm)
      finish(ch, proto::RangeStatus::kNoEcho, 0);
    else if (mm < config_.min_range_mm)
      finish(ch, proto::RangeStatus::kTooClose, static_cast<std::uint16_t>(mm));
    else
      finish(ch, proto::RangeStatus::kValid, static_cast<std::uint16_t>(mm));
  }
}

void RangerScheduler::update(std::uint32_t now_us) noexcept {
  for (std::uint8_t ch = 0; ch < config_.count; ++ch) {
    Channel& c = channels_[ch];
    CaptureEdge e;
    while (capture_.pop_edge(ch, e)) on_edge(ch, e);
    if (c.phase == Phase::kWaitRise &&
        elapsed_us(now_us, c.trigger_us) > static_cast<std::int32_t>(config_.rise_timeout_us)) {
      finish(ch, proto::RangeStatus::kFault, 0);
    } else if (c.phase == Phase::kWaitFall &&
               elapsed_us(now_us, c.rise_us) > static_cast<std::int32_t>(config_.echo_timeout_us)) {
      // The line stayed high past the sensor's own 38 ms give-up: treat as nothing in range.
      finish(ch, proto::RangeStatus::kNoEcho, 0);
    }
    if (elapsed_us(now_us, c.next_fire_us) >= 0) {
      // Keep the grid (next += cycle), not now + cycle, so a late update() does not make the
      // stagger drift. A measurement still open at its next trigger is closed as a fault.
      c.next_fire_us += config_.cycle_us;
      if ((config_.enabled_mask & (1u << ch)) == 0) continue;
      if (c.phase != Phase::kIdle) finish(ch, proto::RangeStatus::kFault, 0);
      c.trigger_us = now_us;
      c.phase = Phase::kWaitRise;
      trigger_.pulse(ch);
    }
  }
  if (elapsed_us(now_us, next_cycle_us_) >= 0) {
    next_cycle_us_ += config_.cycle_us;
    ++cycles_;
    cycle_complete_ = true;
  }
}

bool RangerScheduler::take_cycle_complete() noexcept {
  const bool c = cycle_complete_;
  cycle_complete_ = false;
  return c;
}

}  // namespace ge::firmware
