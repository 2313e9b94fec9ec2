#include "host/pipeline/sink_stage.hpp"

namespace ge::pipeline {

SinkStage::SinkStage(core::FramePool<FrameRecord>& pool, core::SpscRing<core::FrameHandle>& in,
                     const core::Clock& clock)
    : core::Stage("sink"), pool_(pool), in_(in), clock_(clock) {}

SinkStage::~SinkStage() {
  if (last_.valid()) pool_.release(last_);
}

core::StepResult SinkStage::step() noexcept {
  core::FrameHandle* h = in_.front();
  if (h == nullptr) return core::StepResult::kIdle;
  const core::FrameHandle frame = *h;
  in_.pop();
  e2e_.record(clock_.now_ns() - pool_[frame].info.stamp_ns);
  frames_.fetch_add(1, std::memory_order_relaxed);
  if (last_.valid()) pool_.release(last_);
  last_ = frame;
  return core::StepResult::kWorked;
}

}  // namespace ge::pipeline
