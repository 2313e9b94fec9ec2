#pragma once
// What a frame-pool slot holds as a frame travels the pipeline. Buffers are sized once, at
// start-up, from the configured resolutions; stages fill their part in place. Later stages
// (segmentation, projection) add their outputs here.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "hal/camera.hpp"
#include "host/core/clock.hpp"
#include "host/vision/image.hpp"

namespace ge::pipeline {

struct FrameGeometry {
  int capture_width = 0;
  int capture_height = 0;
  int factor = 1;  // capture / working, 1, 2 or 4
  [[nodiscard]] int working_width() const noexcept { return capture_width / factor; }
  [[nodiscard]] int working_height() const noexcept { return capture_height / factor; }
};

class FrameRecord {
 public:
  explicit FrameRecord(const FrameGeometry& g)
      : raw(static_cast<std::size_t>(g.capture_width) * g.capture_height * 2),
        planes_storage_(static_cast<std::size_t>(g.working_width()) * g.working_height() * kPlanes),
        working_width_(g.working_width()),
        working_height_(g.working_height()) {}

  hal::FrameInfo info;              // as delivered by the camera
  std::vector<std::uint8_t> raw;    // the captured YUYV bytes
  core::Nanos preprocessed_ns = 0;  // pipeline clock when preprocessing finished

  // Y, R, G, B, U, V planes at working resolution, one contiguous allocation.
  [[nodiscard]] vision::ColourPlanes planes() noexcept {
    const std::size_t n = static_cast<std::size_t>(working_width_) * working_height_;
    auto plane = [&](std::size_t i) {
      return vision::PlaneView{planes_storage_.data() + i * n, working_width_, working_height_,
                               working_width_};
    };
    return vision::ColourPlanes{plane(0), plane(1), plane(2), plane(3), plane(4), plane(5)};
  }
  static constexpr std::size_t kPlanes = 6;
  enum class Plane { kY = 0, kR = 1, kG = 2, kB = 3, kU = 4, kV = 5 };
  [[nodiscard]] vision::ConstPlaneView plane(Plane which) const noexcept {
    const std::size_t n = static_cast<std::size_t>(working_width_) * working_height_;
    return vision::ConstPlaneView(planes_storage_.data() + static_cast<std::size_t>(which) * n,
                                  working_width_, working_height_, working_width_);
  }
  [[nodiscard]] int working_width() const noexcept { return working_width_; }
  [[nodiscard]] int working_height() const noexcept { return working_height_; }

 private:
  std::vector<std::uint8_t> planes_storage_;
  int working_width_;
  int working_height_;
};

}  // namespace ge::pipeline
