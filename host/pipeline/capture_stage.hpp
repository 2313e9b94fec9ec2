#pragma once
// Capture stage (a source): takes a free pool slot, lets the camera fill it and hands it to
// the first processing stage through a freshest-frame-wins mailbox.
//
// Overflow policy: nothing blocks. If the consumer has not taken the previous frame, the
// new one replaces it and the old one is dropped (counted). If the pool is empty the
// camera is not read this step (counted as a drop once per lost frame period); frames the
// device itself dropped show as sequence gaps and are counted too.

#include <cstdint>

#include "hal/camera.hpp"
#include "host/core/frame_mailbox.hpp"
#include "host/core/frame_pool.hpp"
#include "host/core/stage.hpp"
#include "host/pipeline/frame_record.hpp"

namespace ge::pipeline {

struct CaptureCounters {
  std::uint64_t displaced = 0;      // replaced in the mailbox before being processed
  std::uint64_t pool_empty = 0;     // steps with no free slot
  std::uint64_t device_gaps = 0;    // frames the device skipped (sequence gaps)
  std::uint64_t device_errors = 0;  // capture() errors other than "no frame yet"
};

class CaptureStage final : public core::Stage {
 public:
  // max_frames: stop after this many frames (0: run until stopped).
  CaptureStage(hal::Camera& camera, core::FramePool<FrameRecord>& pool, core::FrameMailbox& out,
               core::Nanos timeout_ns, std::uint64_t max_frames = 0);

  [[nodiscard]] core::StepResult step() noexcept override;
  [[nodiscard]] bool is_source() const noexcept override { return true; }

  // Read after the runner has joined (plain counters owned by the stage's thread).
  [[nodiscard]] const CaptureCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] std::uint64_t captured() const noexcept { return captured_; }
  // The last error the camera reported (for the operator; kOk when none).
  [[nodiscard]] core::Error last_error() const noexcept { return last_error_; }

 private:
  hal::Camera& camera_;
  core::FramePool<FrameRecord>& pool_;
  core::FrameMailbox& out_;
  core::Nanos timeout_ns_;
  std::uint64_t max_frames_;
  std::uint64_t captured_ = 0;
  bool have_sequence_ = false;
  std::uint32_t last_sequence_ = 0;
  bool pool_was_empty_ = false;
  CaptureCounters counters_;
  core::Error last_error_{};
};

}  // namespace ge::pipeline
