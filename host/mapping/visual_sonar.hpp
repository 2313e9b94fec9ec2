#pragma once
// "Visual sonar": the nearest obstacle along each bearing across the camera's field of view,
// for the planner and for users. Lin et al. II: "once the ground and off-ground areas are
// isolated, the range information can be obtained by applying IPT and ray tracing".
//
// Start-up: for each bearing bin, the floor ray from the robot's origin is traced through
// the image (vision::project_floor_point, HMMR eq. 1) in 2 mm steps out to max_range_mm;
// each pixel it crosses is stored once, with the distance at which the ray enters it.
// Per frame: walk each ray outward in the floor mask; the first run of min_obstacle_run
// non-floor pixels is the obstacle's base, at the entry distance of its first pixel (the
// boundary between the last floor pixel and the first obstacle pixel). Integer only.
//
// Distances are from the robot's origin (base centre on the floor); bearing 0 is the robot's
// x axis, positive to the left; bin i is centred at (i - (count - 1) / 2) * bin_width_rad.

#include <array>
#include <cstdint>
#include <vector>

#include "host/vision/ground_projection.hpp"
#include "host/vision/image.hpp"

namespace ge::mapping {

struct VisualSonarConfig {
  double bin_width_rad = 3.14159265358979 / 180.0;  // 1 degree
  std::int32_t max_range_mm = 6000;                 // Lin et al. Table I: 1.6 m to 6 m
  std::int32_t min_obstacle_run = 2;                // non-floor pixels in a row along a ray
};

struct VisualSonarBins {
  static constexpr std::size_t kMaxBins = 181;
  static constexpr std::uint16_t kNotSeen = 0xFFFF;     // the ray is outside the view
  static constexpr std::uint16_t kNoObstacle = 0xFFFE;  // floor out to seen_mm
  std::uint16_t count = 0;
  float bin_width_rad = 0;
  std::array<std::uint16_t, kMaxBins> distance_mm{};  // or kNotSeen / kNoObstacle
  std::array<std::uint16_t, kMaxBins> seen_mm{};      // how far the ray is in view (0: not)

  [[nodiscard]] double bearing_rad(std::size_t i) const noexcept {
    return (static_cast<double>(i) - (count - 1) / 2.0) * bin_width_rad;
  }
  // The bin whose centre is nearest to bearing (clamped to the range of bins).
  [[nodiscard]] std::size_t bin_of(double bearing_rad) const noexcept;
};

class VisualSonar {
 public:
  struct Sample {
    std::uint16_t x, y;      // the pixel
    std::uint16_t entry_mm;  // where the ray enters it
  };

  // Throws std::invalid_argument for a bad config (bin width, range 1..65000 mm).
  VisualSonar(const vision::CameraGeometry& geometry, int width, int height,
              const VisualSonarConfig& config);

  // mask: 255 floor / 0 not, width x height (else every bin is kNotSeen).
  void measure(vision::ConstPlaneView mask, VisualSonarBins& out) const noexcept;
  // Every bin kNotSeen (a frame without a floor model).
  void not_seen(VisualSonarBins& out) const noexcept;

  [[nodiscard]] std::size_t bins() const noexcept { return offsets_.size() - 1; }
  [[nodiscard]] const VisualSonarConfig& config() const noexcept { return config_; }

 private:
  VisualSonarConfig config_;
  int width_, height_;
  std::vector<Sample> samples_;
  std::vector<std::uint32_t> offsets_;  // bin i: samples_[offsets_[i], offsets_[i + 1])
};

}  // namespace ge::mapping
