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
    return vision::ColourPlanes{mutable_plane(0), mutable_plane(1), mutable_plane(2),
                                mutable_plane(3), mutable_plane(4), mutable_plane(5)};
  }
  // Six colour planes, then the segmentation's floor mask and confidence.
  static constexpr std::size_t kPlanes = 8;
  enum class Plane { kY = 0, kR = 1, kG = 2, kB = 3, kU = 4, kV = 5 };
  [[nodiscard]] vision::ConstPlaneView plane(Plane which) const noexcept {
    return const_plane(static_cast<std::size_t>(which));
  }
  // Segmentation output: 255 floor / 0 not floor, and the floor confidence (0..255).
  [[nodiscard]] vision::PlaneView floor_mask() noexcept { return mutable_plane(6); }
  [[nodiscard]] vision::PlaneView floor_confidence() noexcept { return mutable_plane(7); }
  [[nodiscard]] vision::ConstPlaneView floor_mask() const noexcept { return const_plane(6); }
  [[nodiscard]] vision::ConstPlaneView floor_confidence() const noexcept { return const_plane(7); }
  bool floor_valid = false;  // the segmentation had a floor model for this frame

  [[nodiscard]] int working_width() const noexcept { return working_width_; }
  [[nodiscard]] int working_height() const noexcept { return working_height_; }

 private:
  [[nodiscard]] vision::PlaneView mutable_plane(std::size_t i) noexcept {
    const std::size_t n = static_cast<std::size_t>(working_width_) * working_height_;
    return vision::PlaneView{planes_storage_.data() + i * n, working_width_, working_height_,
                             working_width_};
  }
  [[nodiscard]] vision::ConstPlaneView const_plane(std::size_t i) const noexcept {
    const std::size_t n = static_cast<std::size_t>(working_width_) * working_height_;
    return vision::ConstPlaneView(planes_storage_.data() + i * n, working_width_, working_height_,
                                  working_width_);
  }

  std::vector<std::uint8_t> planes_storage_;
  int working_width_;
  int working_height_;
};

}  // namespace ge::pipeline
