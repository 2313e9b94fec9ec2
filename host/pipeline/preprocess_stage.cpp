#include "host/pipeline/preprocess_stage.hpp"

#include "host/vision/yuyv_preprocess.hpp"

namespace ge::pipeline {

PreprocessStage::PreprocessStage(const FrameGeometry& geometry, core::FramePool<FrameRecord>& pool,
                                 core::FrameMailbox& in, core::SpscRing<core::FrameHandle>& out,
                                 const core::Clock& clock)
    : core::Stage("preprocess"),
      geometry_(geometry),
      pool_(pool),
      in_(in),
      out_(out),
      clock_(clock) {}

core::StepResult PreprocessStage::step() noexcept {
  const core::FrameHandle h = in_.take();
  if (!h.valid()) return core::StepResult::kIdle;
  FrameRecord& rec = pool_[h];
  const hal::FrameInfo& info = rec.info;
  const std::size_t expected =
      static_cast<std::size_t>(geometry_.capture_width) * geometry_.capture_height * 2;
  // A camera that changed format under us, or a short buffer, must not be read past its end.
  if (info.format != hal::PixelFormat::kYuyv ||
      info.width != static_cast<std::uint32_t>(geometry_.capture_width) ||
      info.height != static_cast<std::uint32_t>(geometry_.capture_height) ||
      info.bytes_used < expected) {
    ++rejected_;
    stats().add_error();
    pool_.release(h);
    return core::StepResult::kWorked;
  }
  const vision::YuyvView src{rec.raw.data(), geometry_.capture_width, geometry_.capture_height,
                             geometry_.capture_width * 2};
  vision::yuyv_to_planes(src, geometry_.factor, rec.planes());
  rec.preprocessed_ns = clock_.now_ns();
  if (!out_.try_push(h)) {
    pool_.release(h);
    stats().add_drops();
  }
  return core::StepResult::kWorked;
}

}  // namespace ge::pipeline
