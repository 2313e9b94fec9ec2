#pragma once
// Scores a floor mask against ground truth, the figures of issue 4 and of the papers:
// pixel accuracy, obstacle miss rate (obstacle pixels called floor; Gittoes & Green report
// 12%), false obstacle rate (floor pixels called obstacle; Maier et al. 3-6%), and the
// Tanimoto index of the floor region, HMMR eq. 7: TI = |A and B| / |A or B| (the floor IoU).
//
// Masks: prediction 255 (or any non-zero) = floor. Ground truth: kTruthFloor = floor,
// kTruthObstacle = not floor, anything else (e.g. 128, "not visible") is left out.

#include <cstdint>

#include "host/vision/image.hpp"

namespace ge::vision {

inline constexpr std::uint8_t kTruthFloor = 255;
inline constexpr std::uint8_t kTruthObstacle = 0;

struct MaskCounts {
  std::uint64_t floor_as_floor = 0;        // true positives
  std::uint64_t floor_as_obstacle = 0;     // false obstacles
  std::uint64_t obstacle_as_floor = 0;     // missed obstacles
  std::uint64_t obstacle_as_obstacle = 0;  // true negatives
  MaskCounts& operator+=(const MaskCounts& o) noexcept {
    floor_as_floor += o.floor_as_floor;
    floor_as_obstacle += o.floor_as_obstacle;
    obstacle_as_floor += o.obstacle_as_floor;
    obstacle_as_obstacle += o.obstacle_as_obstacle;
    return *this;
  }
  [[nodiscard]] std::uint64_t scored() const noexcept {
    return floor_as_floor + floor_as_obstacle + obstacle_as_floor + obstacle_as_obstacle;
  }
  [[nodiscard]] double pixel_accuracy() const noexcept {
    const auto n = scored();
    return n == 0 ? 0.0
                  : static_cast<double>(floor_as_floor + obstacle_as_obstacle) /
                        static_cast<double>(n);
  }
  [[nodiscard]] double obstacle_miss_rate() const noexcept {
    const auto n = obstacle_as_floor + obstacle_as_obstacle;
    return n == 0 ? 0.0 : static_cast<double>(obstacle_as_floor) / static_cast<double>(n);
  }
  [[nodiscard]] double false_obstacle_rate() const noexcept {
    const auto n = floor_as_floor + floor_as_obstacle;
    return n == 0 ? 0.0 : static_cast<double>(floor_as_obstacle) / static_cast<double>(n);
  }
  // HMMR eq. 7. Both masks without floor agree perfectly: 1.
  [[nodiscard]] double tanimoto() const noexcept {
    const auto uni = floor_as_floor + floor_as_obstacle + obstacle_as_floor;
    return uni == 0 ? 1.0 : static_cast<double>(floor_as_floor) / static_cast<double>(uni);
  }
};

[[nodiscard]] MaskCounts count_mask(const ConstPlaneView& predicted,
                                    const ConstPlaneView& truth) noexcept;

}  // namespace ge::vision
