#pragma once
// The sensor side of the seed step: turns ranger readings and the IMU's attitude into a
// SeedState for the segmentation stage (segment_stage.hpp).
//   - HMMR eq. 1: each of the two most forward-looking rangers gives an obstacle base point
//     on the floor at its range (its maximum range when there is no echo: "in the absence of
//     any obstacles, the sonar sensors return the maximum range"), projected into the image
//     with the camera's mounting and the IMU's roll and pitch; the line through the two is
//     the eq. 2 base line.
//   - Where both echoes are real (not "no echo"), the columns their cones cover at the echo
//     range form an obstacle band: above the base line there, nothing is floor.
//   - The horizon (horizon_band()): above the image of the floor far ahead, a flat floor
//     (HMMR eq. 1's assumption) shows nothing, whatever colour is there (walls the floor's
//     colour, sky, lights). Published as one of SeedState::bands.
//   - Yu et al. Fig. 6: the safe region in front of the robot is used only while no ranger
//     sees an obstacle closer than safe_distance_mm.
// Runs at sensor rate on the sensor lane (or in the simulator's lockstep loop), never on the
// frame path; a handful of points per call.

#include <optional>
#include <span>
#include <vector>

#include "hal/imu.hpp"
#include "hal/range_sensor.hpp"
#include "host/mapping/grid_types.hpp"
#include "host/pipeline/segment_stage.hpp"
#include "host/vision/ground_projection.hpp"

namespace ge::pipeline {

struct RangerPlacement {
  double x_mm = 0, y_mm = 0, yaw_rad = 0;
  std::uint32_t max_mm = 4500;
  double beam_width_rad = 0.26;  // full cone angle (HC-SR04 class: about 15 degrees)
};

struct SeedLaneConfig {
  // Camera at the working resolution (intrinsics scaled); empty: uncalibrated, no base line.
  std::optional<vision::CameraGeometry> camera;
  std::vector<RangerPlacement> rangers;
  std::uint32_t safe_distance_mm = 600;
  // Half the width, in working pixels, of the band an obstacle feature clears above the
  // floor under it (SeedState::feature_bands): the stand-in's features have 9 x 9 capture
  // pixels of obstacle around them.
  std::int32_t feature_band_half_width_px = 3;
  // Two obstacle features whose feet are neighbours in the image and at most this far apart
  // on the floor are joined by a band along the line through their feet (seed_lane.cpp;
  // 0: never). Keep it below the narrowest gap the robot drives through (its width).
  // `groundeye sim --trials 100 --no-navigation --no-distance`, seeds 1 / 3, 0 -> 200 mm
  // (obstacle miss, false obstacle, mean Tanimoto): 0.0223 / 0.0260 -> 0.0194 / 0.0220,
  // 0.0298 / 0.0372 -> 0.0300 / 0.0376, 0.9596 / 0.9492 -> 0.9605 / 0.9503; 350 mm on seed
  // 1: miss 0.0187, false obstacle 0.0302.
  double feature_join_mm = 200;
};

// The horizon as a band over every column: above the image of the floor 100 m ahead of the
// camera nothing is floor (a flat floor, as HMMR eq. 1 assumes). Nothing when the camera
// looks so far up or rolls so far that the line cannot be formed.
[[nodiscard]] std::optional<vision::ObstacleBand> horizon_band(
    const vision::CameraGeometry& g) noexcept;

class SeedLane {
 public:
  explicit SeedLane(SeedLaneConfig config);

  // ranges: one reading per configured ranger (fewer: the rest count as absent).
  // imu: the latest sample, or null. ground_points: from the motion lane (may be empty);
  // obstacle_features too (robot frame, triangulated; SeedState::feature_bands).
  [[nodiscard]] SeedState compute(
      std::span<const hal::RangeReading> ranges, const hal::ImuSample* imu,
      std::span<const vision::ImagePoint> ground_points, core::Nanos stamp_ns,
      std::span<const mapping::FeaturePoint> obstacle_features = {}) const noexcept;

 private:
  SeedLaneConfig config_;
  std::vector<std::size_t> forward_;  // indices of the (up to) two most forward rangers
};

}  // namespace ge::pipeline
