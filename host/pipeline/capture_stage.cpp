#include "host/pipeline/capture_stage.hpp"

namespace ge::pipeline {

CaptureStage::CaptureStage(hal::Camera& camera, core::FramePool<FrameRecord>& pool,
                           core::FrameMailbox& out, core::Nanos timeout_ns,
                           std::uint64_t max_frames)
    : core::Stage("capture"),
      camera_(camera),
      pool_(pool),
      out_(out),
      timeout_ns_(timeout_ns),
      max_frames_(max_frames) {}

core::StepResult CaptureStage::step() noexcept {
  if (max_frames_ != 0 && captured_ >= max_frames_) return core::StepResult::kFinished;
  const core::FrameHandle h = pool_.acquire();
  if (!h.valid()) {
    // Count an empty pool once per episode, not once per spin.
    if (!pool_was_empty_) {
      ++counters_.pool_empty;
      stats().add_drops();
    }
    pool_was_empty_ = true;
    return core::StepResult::kIdle;
  }
  pool_was_empty_ = false;
  FrameRecord& rec = pool_[h];
  const core::Result<hal::FrameInfo> got = camera_.capture(rec.raw, timeout_ns_);
  if (!got.ok()) {
    pool_.release(h);
    if (got.error().code != core::ErrorCode::kWouldBlock) {
      ++counters_.device_errors;
      last_error_ = got.error();
      stats().add_error();
    }
    return core::StepResult::kIdle;
  }
  rec.info = got.value();
  if (have_sequence_ && rec.info.sequence > last_sequence_ + 1) {
    const std::uint64_t gap = rec.info.sequence - last_sequence_ - 1;
    counters_.device_gaps += gap;
    stats().add_drops(gap);
  }
  have_sequence_ = true;
  last_sequence_ = rec.info.sequence;
  ++captured_;
  const core::FrameHandle displaced = out_.publish(h);
  if (displaced.valid()) {
    pool_.release(displaced);
    ++counters_.displaced;
    stats().add_drops();
  }
  return core::StepResult::kWorked;
}

}  // namespace ge::pipeline
