#include "host/app/perception_pipeline.hpp"

namespace ge::app {

namespace {

pipeline::FrameGeometry geometry_of(const RobotConfig& c) {
  return pipeline::FrameGeometry{static_cast<int>(c.camera.width),
                                 static_cast<int>(c.camera.height),
                                 static_cast<int>(c.decimation())};
}

core::ThreadSpec spec(const char* name, const ThreadConfig& t) {
  return core::ThreadSpec{name, t.cpu, t.priority};
}

}  // namespace

PerceptionPipeline::PerceptionPipeline(const RobotConfig& config, hal::Camera& camera,
                                       const core::Clock& clock, const core::Clock& timing_clock,
                                       const PipelineOptions& options, core::StageRunner::LogFn log)
    : geometry_(geometry_of(config)),
      pool_(config.pipeline.frame_pool,
            [this](std::size_t) { return pipeline::FrameRecord(geometry_); }),
      preprocessed_(config.pipeline.ring_capacity),
      segmented_(config.pipeline.ring_capacity),
      capture_(camera, pool_, captured_, options.capture_timeout_ns, options.max_frames),
      preprocess_(geometry_, pool_, captured_, preprocessed_, clock),
      segment_(geometry_, pool_, preprocessed_, segmented_, &seeds_),
      sink_(pool_, segmented_, clock),
      runner_(timing_clock, std::move(log)),
      timing_clock_(timing_clock) {
  runner_.add_group(spec("ge-capture", config.pipeline.capture), {&capture_});
  runner_.add_group(spec("ge-process", config.pipeline.process), {&preprocess_, &segment_, &sink_});
}

bool PerceptionPipeline::step_once() noexcept {
  const std::uint64_t before = sink_.frames();
  // Pipeline order, as the runner's groups were added.
  core::Stage* const stages[] = {&capture_, &preprocess_, &segment_, &sink_};
  for (core::Stage* stage : stages) {
    const core::Nanos t0 = timing_clock_.now_ns();
    if (stage->step() == core::StepResult::kWorked) {
      stage->stats().record_latency(timing_clock_.now_ns() - t0);
    }
  }
  return sink_.frames() > before;
}

core::Status PerceptionPipeline::start() {
  return runner_.start();
}

const pipeline::FrameRecord* PerceptionPipeline::last_frame() const noexcept {
  const core::FrameHandle h = sink_.last_frame();
  return h.valid() ? &pool_[h] : nullptr;
}

}  // namespace ge::app
