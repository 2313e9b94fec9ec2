#pragma once
// Grid stage: after segmentation, projects the floor mask into camera cells (mapping::
// CameraCellProjector), scrolls the robot-centred occupancy grid to the latest odometry pose,
// integrates the camera cells, any new ranger readings (sonar cones, weighted below the
// camera where both see a cell) and any new obstacle feature points, measures the visual sonar, and
// publishes a GridSnapshot into grid_channel() for the planner and telemetry. Then hands the frame
// on.
//
// Inputs are latest-value channels the app publishes into: the robot's pose (odometry) and
// the rangers' latest readings, the motion lane's obstacle features; with no pose published the
// robot stays at the world origin, with no ranges only the camera maps. A frame whose segmentation
// had no floor model updates nothing from the camera (its bins read "not seen"). The snapshot is a
// fixed-size value, so publishing copies but never allocates.

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "hal/range_sensor.hpp"
#include "host/core/frame_pool.hpp"
#include "host/core/latest_value.hpp"
#include "host/core/spsc_ring.hpp"
#include "host/core/stage.hpp"
#include "host/mapping/camera_cells.hpp"
#include "host/mapping/grid_types.hpp"
#include "host/mapping/occupancy_grid.hpp"
#include "host/mapping/visual_sonar.hpp"
#include "host/pipeline/frame_record.hpp"

namespace ge::pipeline {

struct PoseState {
  mapping::Pose2D pose;
  core::Nanos stamp_ns = 0;
};

struct RangeState {
  static constexpr std::size_t kMaxRangers = 16;
  std::uint32_t count = 0;
  std::array<hal::RangeReading, kMaxRangers> readings{};
  core::Nanos stamp_ns = 0;
};

// Obstacle feature points from the motion lane (mapping::FeaturePoint, robot frame at the
// frame they were seen in); each publication is evidence once.
struct FeatureState {
  static constexpr std::size_t kMaxPoints = 64;
  std::uint32_t count = 0;
  std::array<mapping::FeaturePoint, kMaxPoints> points{};
  core::Nanos stamp_ns = 0;
};

// What the planner reads: the grid as ROS OccupancyGrid data, the visual sonar, the pose the
// grid was built at and the frame it came from.
struct GridSnapshot {
  static constexpr std::int32_t kMaxSide = 128;  // cells per side the channel carries
  mapping::GridInfo info;                        // width == height == cells per side
  std::array<std::int8_t, static_cast<std::size_t>(kMaxSide) * kMaxSide> cells{};
  mapping::VisualSonarBins sonar;
  mapping::Pose2D pose;
  core::Nanos frame_stamp_ns = 0;  // capture time of the frame
  std::uint32_t frame_sequence = 0;
  bool camera_valid = false;  // the frame's segmentation had a floor model
};

struct GridStageConfig {
  vision::CameraGeometry camera;  // at the working resolution
  mapping::GridConfig grid;
  mapping::VisualSonarConfig sonar;
  std::vector<mapping::RangerGeometry> rangers;
  // The robot's footprint (half length along the heading, half width), cleared to free
  // every frame (OccupancyGrid::clear_footprint); 0: not cleared.
  std::int32_t footprint_half_length_mm = 0, footprint_half_width_mm = 0;
};

class GridStage final : public core::Stage {
 public:
  // Start-up: builds the lookup tables; throws std::invalid_argument for a grid larger than
  // GridSnapshot::kMaxSide, more rangers than RangeState::kMaxRangers, or a camera that sees
  // no floor. pose, ranges and features may be null.
  GridStage(const FrameGeometry& geometry, const GridStageConfig& config,
            core::FramePool<FrameRecord>& pool, core::SpscRing<core::FrameHandle>& in,
            core::SpscRing<core::FrameHandle>& out, const core::LatestValue<PoseState>* pose,
            const core::LatestValue<RangeState>* ranges, core::LatestValue<GridSnapshot>& grid_out,
            const core::LatestValue<FeatureState>* features = nullptr);

  [[nodiscard]] core::StepResult step() noexcept override;

  [[nodiscard]] const mapping::OccupancyGrid& grid() const noexcept { return grid_; }
  // Every cell unknown again. Not thread-safe: call it only while the stage is not running
  // (lockstep mode, between steps).
  void reset() noexcept { grid_.clear(); }
  [[nodiscard]] const mapping::CameraObservation& last_observation() const noexcept {
    return observation_;
  }
  [[nodiscard]] const mapping::CameraCellProjector& projector() const noexcept {
    return projector_;
  }

 private:
  core::FramePool<FrameRecord>& pool_;
  core::SpscRing<core::FrameHandle>& in_;
  core::SpscRing<core::FrameHandle>& out_;
  const core::LatestValue<PoseState>* pose_in_;
  const core::LatestValue<RangeState>* ranges_in_;
  const core::LatestValue<FeatureState>* features_in_;
  core::LatestValue<GridSnapshot>& grid_out_;
  std::vector<mapping::RangerGeometry> rangers_;
  mapping::CameraCellProjector projector_;
  mapping::VisualSonar sonar_;
  mapping::OccupancyGrid grid_;
  mapping::CameraObservation observation_;
  std::uint64_t pose_cursor_ = 0, range_cursor_ = 0, feature_cursor_ = 0;
  core::LatestValue<PoseState>::Read pose_read_{};
  core::LatestValue<RangeState>::Read range_read_{};
  core::LatestValue<FeatureState>::Read feature_read_{};
  mapping::Pose2D robot_{};
  std::int32_t footprint_half_length_mm_ = 0, footprint_half_width_mm_ = 0;
  GridSnapshot snapshot_{};
};

}  // namespace ge::pipeline
