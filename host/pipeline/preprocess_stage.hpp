#pragma once
// Preprocess stage: YUYV at capture resolution -> Y, R, G, B planes at working resolution
// (vision::yuyv_to_planes), in place in the frame record.
//
// Input: the capture mailbox (freshest frame wins). Output: an SPSC ring of handles.
// Overflow policy on the output: when the ring is full the processed frame is dropped
// (released to the pool and counted), so this stage never waits for the next one.

#include <cstdint>

#include "host/core/clock.hpp"
#include "host/core/frame_mailbox.hpp"
#include "host/core/frame_pool.hpp"
#include "host/core/spsc_ring.hpp"
#include "host/core/stage.hpp"
#include "host/pipeline/frame_record.hpp"

namespace ge::pipeline {

class PreprocessStage final : public core::Stage {
 public:
  PreprocessStage(const FrameGeometry& geometry, core::FramePool<FrameRecord>& pool,
                  core::FrameMailbox& in, core::SpscRing<core::FrameHandle>& out,
                  const core::Clock& clock);

  [[nodiscard]] core::StepResult step() noexcept override;

  [[nodiscard]] std::uint64_t rejected_frames() const noexcept { return rejected_; }

 private:
  FrameGeometry geometry_;
  core::FramePool<FrameRecord>& pool_;
  core::FrameMailbox& in_;
  core::SpscRing<core::FrameHandle>& out_;
  const core::Clock& clock_;
  std::uint64_t rejected_ = 0;  // frames of the wrong size or format (counted as errors)
};

}  // namespace ge::pipeline
