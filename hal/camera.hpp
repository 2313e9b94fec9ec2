#pragma once
// Camera interface: delivers frames into buffers the caller owns (frame-pool slots).

#include <cstddef>
#include <cstdint>
#include <span>

#include "host/core/clock.hpp"
#include "host/core/result.hpp"

namespace ge::hal {

enum class PixelFormat : std::uint8_t {
  kYuyv,   // YUYV 4:2:2 packed, 2 bytes per pixel (V4L2_PIX_FMT_YUYV)
  kMjpeg,  // motion JPEG, variable size; decoded by the driver before delivery
};

[[nodiscard]] constexpr const char* to_string(PixelFormat f) noexcept {
  return f == PixelFormat::kYuyv ? "YUYV" : "MJPEG";
}

struct CameraFormat {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  PixelFormat format = PixelFormat::kYuyv;  // format of the bytes capture() delivers
  std::uint32_t fps = 0;                    // nominal frame rate, 0 when unknown

  [[nodiscard]] constexpr std::size_t frame_bytes() const noexcept {
    return static_cast<std::size_t>(width) * height * 2;  // YUYV
  }
};

// Fixed exposure and white balance are recommended: Gittoes & Green (I.A) name automatic
// shutter and white balance as a cause of segmentation failures.
struct ExposureControls {
  bool auto_exposure = false;
  std::int32_t exposure_100us = 100;  // used when !auto_exposure (V4L2 exposure_absolute unit)
  bool auto_white_balance = false;
  std::int32_t white_balance_k = 4600;  // used when !auto_white_balance
  std::int32_t gain = -1;               // -1 leaves the device's gain alone
};

struct FrameInfo {
  core::Nanos stamp_ns = 0;    // capture time, on the monotonic clock
  std::uint32_t sequence = 0;  // driver sequence; gaps mean the device dropped frames
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  PixelFormat format = PixelFormat::kYuyv;
  std::size_t bytes_used = 0;  // bytes written into the destination buffer
};

class Camera {
 public:
  virtual ~Camera() = default;

  // Opens the device and starts streaming. Start-up path.
  [[nodiscard]] virtual core::Status start() = 0;
  // Stops streaming; idempotent.
  virtual void stop() noexcept = 0;

  [[nodiscard]] virtual CameraFormat format() const noexcept = 0;
  [[nodiscard]] virtual core::Status set_controls(const ExposureControls& controls) = 0;

  // Waits at most timeout_ns for the next frame and writes it into dst, which must hold
  // format().frame_bytes(). Errors: kWouldBlock (no frame within the time), kDisconnected
  // (device gone; start() again to reopen), kBadData (corrupt frame, skipped),
  // kInvalidArgument (dst too small). Real-time path: no allocation.
  [[nodiscard]] virtual core::Result<FrameInfo> capture(std::span<std::uint8_t> dst,
                                                        core::Nanos timeout_ns) noexcept = 0;
};

}  // namespace ge::hal
