#pragma once
// The last stage: records each frame's end-to-end latency (capture stamp to now, on the
// pipeline clock), keeps the newest frame for the telemetry lane, and returns every other
// frame to the pool. Later issues put segmentation, projection and mapping before it.

#include <atomic>
#include <cstdint>

#include "host/core/clock.hpp"
#include "host/core/frame_pool.hpp"
#include "host/core/spsc_ring.hpp"
#include "host/core/stage.hpp"
#include "host/core/stage_stats.hpp"
#include "host/pipeline/frame_record.hpp"

namespace ge::pipeline {

class SinkStage final : public core::Stage {
 public:
  SinkStage(core::FramePool<FrameRecord>& pool, core::SpscRing<core::FrameHandle>& in,
            const core::Clock& clock);
  ~SinkStage() override;

  [[nodiscard]] core::StepResult step() noexcept override;

  // Capture-to-sink latency of every frame that reached the end.
  [[nodiscard]] const core::LatencyHistogram& end_to_end() const noexcept { return e2e_; }
  [[nodiscard]] std::uint64_t frames() const noexcept {
    return frames_.load(std::memory_order_relaxed);
  }
  // The newest frame that reached the end; valid after the runner has joined.
  [[nodiscard]] core::FrameHandle last_frame() const noexcept { return last_; }

 private:
  core::FramePool<FrameRecord>& pool_;
  core::SpscRing<core::FrameHandle>& in_;
  const core::Clock& clock_;
  core::LatencyHistogram e2e_;
  std::atomic<std::uint64_t> frames_{0};
  core::FrameHandle last_{};
};

}  // namespace ge::pipeline
