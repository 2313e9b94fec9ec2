#pragma once
// MjpegDecoder: turns one motion-JPEG frame into the YUYV bytes the pipeline expects
// (FrameRecord::raw, CameraFormat::frame_bytes()). V4l2Camera uses one when the camera
// streams MJPEG; the implementation on libjpeg-turbo is LibjpegMjpegDecoder
// (libjpeg_mjpeg_decoder.hpp, target ge_hal_jpeg, built only where libjpeg is found, so this
// interface keeps ge_hal_linux free of it for the cross builds).

#include <cstdint>
#include <span>

#include "host/core/result.hpp"

namespace ge::hal::linux_hal {

class MjpegDecoder {
 public:
  virtual ~MjpegDecoder() = default;

  // Start-up: reserves all working memory for width x height frames (allocates; width even).
  [[nodiscard]] virtual core::Status prepare(std::uint32_t width, std::uint32_t height) = 0;

  // Real-time path (no allocation, no I/O, no exceptions): decodes one JPEG into yuyv, which
  // must hold width * height * 2 bytes. Errors: kBadData (corrupt, truncated or not a
  // baseline JPEG of the prepared size; yuyv is then partly written), kExhausted (the frame
  // needs more working memory than prepare() reserved), kStopped (prepare() not called),
  // kInvalidArgument (yuyv too small).
  [[nodiscard]] virtual core::Status decode(std::span<const std::uint8_t> jpeg,
                                            std::span<std::uint8_t> yuyv) noexcept = 0;
};

}  // namespace ge::hal::linux_hal
