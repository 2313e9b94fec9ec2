// V4l2Camera given an MJPEG decoder, against vivid (kernel tier's VM): vivid offers only raw
// formats (no MJPG fourcc in its module), so these check the negotiation around MJPEG: a
// YUYV mode stays YUYV with a decoder present, and a preference for MJPEG falls back to
// YUYV. The MJPEG decode itself is tested at the byte level (mjpeg_decoder_test.cpp).

#include <gtest/gtest.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hal/linux/libjpeg_mjpeg_decoder.hpp"
#include "hal/linux/v4l2_camera.hpp"
#include "host/core/clock.hpp"

namespace ge::hal::linux_hal {
namespace {

std::optional<std::string> vivid_capture_node() {
  for (const std::string& path : list_devices()) {
    const V4l2Probe p = describe(path);
    if (p.ok && p.info.driver == "vivid") return path;
  }
  return std::nullopt;
}

void capture_three_yuyv_frames(PixelFormat preferred) {
  const std::optional<std::string> path = vivid_capture_node();
  if (!path) GTEST_SKIP() << "no vivid capture device (the kernel tier loads one)";
  const core::MonotonicClock clock;
  V4l2CameraConfig c;
  c.device = *path;
  c.width = 320;
  c.height = 180;
  c.fps = 30;
  c.format = preferred;
  V4l2Camera cam(clock, c, std::make_unique<LibjpegMjpegDecoder>());
  const core::Status s = cam.start();
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(cam.wire_format(), PixelFormat::kYuyv);
  EXPECT_EQ(cam.format().format, PixelFormat::kYuyv);
  std::vector<std::uint8_t> frame(cam.format().frame_bytes());
  for (int i = 0; i < 3; ++i) {
    const core::Result<FrameInfo> f = cam.capture(frame, 2 * core::kNanosPerSecond);
    ASSERT_TRUE(f.ok()) << f.error().message;
    EXPECT_EQ(f->bytes_used, frame.size());
  }
  EXPECT_EQ(cam.counters().jpeg_errors, 0u);
}

TEST(V4l2MjpegOnVivid, AYuyvModeStaysYuyvWithADecoderPresent) {
  capture_three_yuyv_frames(PixelFormat::kYuyv);
}

TEST(V4l2MjpegOnVivid, PreferringMjpegFallsBackToYuyvWhenTheCameraHasNone) {
  capture_three_yuyv_frames(PixelFormat::kMjpeg);
}

}  // namespace
}  // namespace ge::hal::linux_hal
