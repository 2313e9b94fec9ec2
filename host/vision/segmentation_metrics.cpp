#include "host/vision/segmentation_metrics.hpp"

namespace ge::vision {

MaskCounts count_mask(const ConstPlaneView& predicted, const ConstPlaneView& truth) noexcept {
  MaskCounts c;
  for (int y = 0; y < truth.height; ++y) {
    const std::uint8_t* p = predicted.row(y);
    const std::uint8_t* t = truth.row(y);
    for (int x = 0; x < truth.width; ++x) {
      const bool floor = p[x] != 0;
      if (t[x] == kTruthFloor) {
        (floor ? c.floor_as_floor : c.floor_as_obstacle) += 1;
      } else if (t[x] == kTruthObstacle) {
        (floor ? c.obstacle_as_floor : c.obstacle_as_obstacle) += 1;
      }
    }
  }
  return c;
}

}  // namespace ge::vision
