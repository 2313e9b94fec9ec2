#pragma once
// The per-frame pipeline as configured by a robot file: frame pool, hand-offs, stages and
// the runner that drives them. Everything is allocated here, at start-up; after start()
// the stages run without allocation.
//
//   camera -> [capture] -> mailbox (freshest wins) -> [preprocess] -> ring -> [segment]
//          -> ring -> [sink]
//
// The segmentation seeds from seed_channel(), which the sensor lane publishes into; with
// nothing published it seeds from the safe region in front of the robot.
//
// Thread groups come from the robot file: pipeline.capture for the capture stage,
// pipeline.process for the rest.

#include <cstdint>
#include <memory>

#include "hal/camera.hpp"
#include "host/app/robot_config.hpp"
#include "host/core/clock.hpp"
#include "host/core/frame_mailbox.hpp"
#include "host/core/frame_pool.hpp"
#include "host/core/spsc_ring.hpp"
#include "host/core/stage_runner.hpp"
#include "host/pipeline/capture_stage.hpp"
#include "host/pipeline/frame_record.hpp"
#include "host/pipeline/preprocess_stage.hpp"
#include "host/pipeline/segment_stage.hpp"
#include "host/pipeline/sink_stage.hpp"

namespace ge::app {

struct PipelineOptions {
  std::uint64_t max_frames = 0;  // capture this many frames, then drain; 0: until stopped
  core::Nanos capture_timeout_ns = 20 * core::kNanosPerMilli;  // per capture() wait
};

class PerceptionPipeline {
 public:
  // clock: the pipeline's time (frame stamps, latencies): monotonic on a robot, manual in a
  // simulation. timing_clock: what stage latencies are measured with (always real time).
  PerceptionPipeline(const RobotConfig& config, hal::Camera& camera, const core::Clock& clock,
                     const core::Clock& timing_clock, const PipelineOptions& options,
                     core::StageRunner::LogFn log = {});

  [[nodiscard]] core::Status start();
  void request_stop() noexcept { runner_.request_stop(); }
  void join() { runner_.join(); }
  [[nodiscard]] bool finished() const noexcept { return runner_.finished(); }

  // Deterministic single-thread mode, for `groundeye sim` and lockstep tests (the runner's
  // threads and the freshest-wins mailbox make which frames are processed timing dependent):
  // steps every stage once, in pipeline order, on the calling thread, recording latencies
  // on timing_clock as the runner does. Never mix with start(). True when a frame reached
  // the sink.
  [[nodiscard]] bool step_once() noexcept;

  [[nodiscard]] const pipeline::FrameGeometry& geometry() const noexcept { return geometry_; }
  [[nodiscard]] const pipeline::CaptureStage& capture() const noexcept { return capture_; }
  [[nodiscard]] const pipeline::PreprocessStage& preprocess() const noexcept { return preprocess_; }
  [[nodiscard]] const pipeline::SegmentStage& segment() const noexcept { return segment_; }
  [[nodiscard]] const pipeline::SinkStage& sink() const noexcept { return sink_; }
  [[nodiscard]] core::LatestValue<pipeline::SeedState>& seed_channel() noexcept { return seeds_; }
  [[nodiscard]] const core::StageRunner& runner() const noexcept { return runner_; }
  [[nodiscard]] const core::FramePool<pipeline::FrameRecord>& pool() const noexcept {
    return pool_;
  }
  // The newest frame that reached the end (after join()); null when none did.
  [[nodiscard]] const pipeline::FrameRecord* last_frame() const noexcept;

 private:
  pipeline::FrameGeometry geometry_;
  core::FramePool<pipeline::FrameRecord> pool_;
  core::FrameMailbox captured_;
  core::SpscRing<core::FrameHandle> preprocessed_;
  core::SpscRing<core::FrameHandle> segmented_;
  core::LatestValue<pipeline::SeedState> seeds_;
  pipeline::CaptureStage capture_;
  pipeline::PreprocessStage preprocess_;
  pipeline::SegmentStage segment_;
  pipeline::SinkStage sink_;
  core::StageRunner runner_;
  const core::Clock& timing_clock_;
};

}  // namespace ge::app
