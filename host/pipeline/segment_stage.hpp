#pragma once
// Segmentation stage: finds the floor in each preprocessed frame (vision::FloorSegmenter)
// and writes the floor mask and per-pixel floor confidence into the frame record.
//
// Seeds come from the latest sensor state (a latest-value channel written by the sensor
// lane: ranges, attitude, ground feature points), read without blocking; when there is none
// the stage seeds from the safe region alone. Input and output are SPSC rings of handles;
// when the output is full the frame is dropped (released and counted).

#include <array>
#include <cstdint>

#include "host/core/frame_pool.hpp"
#include "host/core/latest_value.hpp"
#include "host/core/spsc_ring.hpp"
#include "host/core/stage.hpp"
#include "host/pipeline/frame_record.hpp"
#include "host/vision/floor_segmenter.hpp"

namespace ge::pipeline {

// What the sensor lane publishes for the seed step, already in image coordinates of the
// working resolution (the lane owns the camera model; see vision/ground_projection.hpp).
struct SeedState {
  static constexpr std::size_t kMaxGroundPoints = 64;
  bool obstacle_close = false;  // a ranger sees something inside the safe distance
  bool has_base_line = false;   // two sonar base points projected (HMMR eq. 1)
  vision::BaseLine base_line{};
  // Where the rangers' echoes say an obstacle stands, one band per forward cone when both
  // echo: image columns [x0, x1] of the cone at its echo range; above the base line there is
  // no floor (the obstacle, or what it hides) unless the mask shows the obstacle that echoed
  // (vision::mask_explains_band()).
  static constexpr std::size_t kMaxEchoBands = 2;
  std::uint32_t echo_band_count = 0;
  std::array<vision::ObstacleBand, kMaxEchoBands> echo_bands{};
  // More bands, each clearing above its line always: the horizon over every column (above
  // the image of the floor 100 m ahead nothing is floor; seed_lane.hpp).
  static constexpr std::size_t kMaxBands = 8;
  std::uint32_t band_count = 0;
  std::array<vision::ObstacleBand, kMaxBands> bands{};
  // One band per obstacle feature of the motion lane (a feature that failed its ground test,
  // triangulated): a level line at the image row of the floor under the feature, over the
  // feature's columns +- SeedLaneConfig::feature_band_half_width_px. Above it there is no
  // floor: the feature proves an obstacle standing there, whatever its colour. Then one per
  // join of two features' feet (SeedLaneConfig::feature_join_mm): the line through them, over
  // the columns between them.
  static constexpr std::size_t kMaxObstaclePoints = 64;
  static constexpr std::size_t kMaxFeatureBands = 2 * kMaxObstaclePoints;
  std::uint32_t feature_band_count = 0;
  std::array<vision::ObstacleBand, kMaxFeatureBands> feature_bands{};
  // The pixels of those features themselves (working resolution, rounded; in the view), the
  // segmentation's sample of what is not floor below the horizon (vision::SeedInputs).
  std::uint32_t obstacle_point_count = 0;
  std::array<vision::ImagePoint, kMaxObstaclePoints> obstacle_points{};
  // The horizon's line itself (the decal fill's foot test, vision/decal_fill.hpp).
  bool has_horizon = false;
  vision::BaseLine horizon{};
  std::uint32_t ground_point_count = 0;  // ground feature points (motion lane)
  std::array<vision::ImagePoint, kMaxGroundPoints> ground_points{};
  core::Nanos stamp_ns = 0;
};

class SegmentStage final : public core::Stage {
 public:
  SegmentStage(const FrameGeometry& geometry, core::FramePool<FrameRecord>& pool,
               core::SpscRing<core::FrameHandle>& in, core::SpscRing<core::FrameHandle>& out,
               const core::LatestValue<SeedState>* seeds,
               const vision::SegmenterParams& params = {});

  [[nodiscard]] core::StepResult step() noexcept override;

  [[nodiscard]] std::uint64_t frames_without_model() const noexcept { return no_model_; }
  // Forgets the previous frame's floor (HMMR eq. 5's recall term). Not thread-safe: call it
  // only while the stage is not running (lockstep mode, between steps).
  void reset() noexcept { segmenter_.reset(); }

 private:
  core::FramePool<FrameRecord>& pool_;
  core::SpscRing<core::FrameHandle>& in_;
  core::SpscRing<core::FrameHandle>& out_;
  const core::LatestValue<SeedState>* seeds_;
  std::uint64_t seed_cursor_ = 0;
  core::LatestValue<SeedState>::Read seed_read_{};
  vision::FloorSegmenter segmenter_;
  std::uint64_t no_model_ = 0;
};

}  // namespace ge::pipeline
