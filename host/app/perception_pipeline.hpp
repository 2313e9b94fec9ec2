#pragma once
// The per-frame pipeline as configured by a robot file: frame pool, hand-offs, stages and
// the runner that drives them. Everything is allocated here, at start-up; after start()
// the stages run without allocation.
//
//   camera -> [capture] -> mailbox (freshest wins) -> [preprocess] -> ring -> [segment]
//          -> ring -> [grid] -> ring -> [sink]
//
// The segmentation seeds from seed_channel(), which the sensor lane publishes into; with
// nothing published it seeds from the safe region in front of the robot. The grid stage
// (pipeline/grid_stage.hpp) reads the odometry pose from pose_channel() and the rangers'
// readings from range_channel(), both published by the app (and the motion lane's obstacle
// features from feature_channel(), which only `groundeye sim` publishes), and publishes the
// occupancy grid and visual sonar into grid_channel() for the planner. It needs the camera's
// geometry: the robot file's intrinsics, or with the sim camera the simulator's 60 degree pinhole;
// an uncalibrated real camera has no grid stage (has_grid() false, nothing is published).
//
// Thread groups come from the robot file: pipeline.capture for the capture stage,
// pipeline.process for the rest.

#include <cstdint>
#include <memory>
#include <optional>

#include "hal/camera.hpp"
#include "host/app/robot_config.hpp"
#include "host/core/clock.hpp"
#include "host/core/frame_mailbox.hpp"
#include "host/core/frame_pool.hpp"
#include "host/core/spsc_ring.hpp"
#include "host/core/stage_runner.hpp"
#include "host/pipeline/capture_stage.hpp"
#include "host/pipeline/frame_record.hpp"
#include "host/pipeline/grid_stage.hpp"
#include "host/pipeline/preprocess_stage.hpp"
#include "host/pipeline/seed_lane.hpp"
#include "host/pipeline/segment_stage.hpp"
#include "host/pipeline/sink_stage.hpp"

namespace ge::app {

// The camera at the working resolution (intrinsics scaled by the decimation, pixel centres
// kept: c' = (c + 0.5) / factor - 0.5), at its mount; nothing for an uncalibrated camera
// that is not the simulator's (whose 60 degree pinhole is known).
[[nodiscard]] std::optional<vision::CameraGeometry> working_camera_geometry(const RobotConfig& c);
// The grid stage's configuration from the robot file (grid section, rangers, camera).
[[nodiscard]] pipeline::GridStageConfig grid_stage_config(const RobotConfig& c,
                                                          const vision::CameraGeometry& camera);
// The seed lane's view of the robot: the rangers and the camera (as
// working_camera_geometry(); without it the lane makes no sonar base line).
[[nodiscard]] pipeline::SeedLaneConfig seed_lane_config(const RobotConfig& c);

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
  // Lockstep mode only, between step_once() calls: forgets what was learnt of the world, the
  // floor model and the map, as when the robot is put down somewhere else (each world of
  // `groundeye sim --trials` starts from nothing, not from the previous room's map).
  void reset_world_state() noexcept {
    segment_.reset();
    if (grid_) grid_->reset();
  }

  [[nodiscard]] const pipeline::FrameGeometry& geometry() const noexcept { return geometry_; }
  [[nodiscard]] const pipeline::CaptureStage& capture() const noexcept { return capture_; }
  [[nodiscard]] const pipeline::PreprocessStage& preprocess() const noexcept { return preprocess_; }
  [[nodiscard]] const pipeline::SegmentStage& segment() const noexcept { return segment_; }
  [[nodiscard]] const pipeline::SinkStage& sink() const noexcept { return sink_; }
  [[nodiscard]] core::LatestValue<pipeline::SeedState>& seed_channel() noexcept { return seeds_; }
  [[nodiscard]] core::LatestValue<pipeline::PoseState>& pose_channel() noexcept { return poses_; }
  [[nodiscard]] core::LatestValue<pipeline::RangeState>& range_channel() noexcept {
    return ranges_;
  }
  [[nodiscard]] core::LatestValue<pipeline::FeatureState>& feature_channel() noexcept {
    return features_;
  }
  [[nodiscard]] const core::LatestValue<pipeline::GridSnapshot>& grid_channel() const noexcept {
    return grid_channel_;
  }
  [[nodiscard]] bool has_grid() const noexcept { return grid_ != nullptr; }
  [[nodiscard]] const pipeline::GridStage* grid() const noexcept { return grid_.get(); }
  [[nodiscard]] const core::StageRunner& runner() const noexcept { return runner_; }
  [[nodiscard]] const core::FramePool<pipeline::FrameRecord>& pool() const noexcept {
    return pool_;
  }
  // The newest frame that reached the end (after join()); null when none did.
  [[nodiscard]] const pipeline::FrameRecord* last_frame() const noexcept;

 private:
  std::unique_ptr<pipeline::GridStage> make_grid_stage(const RobotConfig& c);

  pipeline::FrameGeometry geometry_;
  core::FramePool<pipeline::FrameRecord> pool_;
  core::FrameMailbox captured_;
  core::SpscRing<core::FrameHandle> preprocessed_;
  core::SpscRing<core::FrameHandle> segmented_;
  core::SpscRing<core::FrameHandle> mapped_;
  core::LatestValue<pipeline::SeedState> seeds_;
  core::LatestValue<pipeline::PoseState> poses_;
  core::LatestValue<pipeline::RangeState> ranges_;
  core::LatestValue<pipeline::FeatureState> features_;
  core::LatestValue<pipeline::GridSnapshot> grid_channel_;
  std::optional<vision::CameraGeometry> camera_geometry_;
  pipeline::CaptureStage capture_;
  pipeline::PreprocessStage preprocess_;
  pipeline::SegmentStage segment_;
  std::unique_ptr<pipeline::GridStage> grid_;  // null without a camera geometry
  pipeline::SinkStage sink_;
  core::StageRunner runner_;
  const core::Clock& timing_clock_;
};

}  // namespace ge::app
