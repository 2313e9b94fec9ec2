// V4l2Camera and device discovery. Error paths run everywhere; the capture tests run
// against the kernel's vivid driver and skip where none is loaded (the kernel tier's VM
// loads it, tests/kernel/).

#include "hal/linux/v4l2_camera.hpp"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "hal/linux/reconnect_backoff.hpp"
#include "hal/linux/unique_fd.hpp"
#include "host/core/clock.hpp"
#include "tests/linux/device_tests.hpp"
#include "tests/support/temp_path.hpp"

namespace ge::hal::linux_hal {
namespace {

using core::ErrorCode;
using ::testing::HasSubstr;

constexpr core::Nanos kFrameWait = 2 * core::kNanosPerSecond;  // vivid under TCG is slow

V4l2CameraConfig config(const std::string& device, std::uint32_t width = 640,
                        std::uint32_t height = 480, std::uint32_t fps = 30) {
  V4l2CameraConfig c;
  c.device = device;
  c.width = width;
  c.height = height;
  c.fps = fps;
  return c;
}

V4l2CameraConfig with_backoff(V4l2CameraConfig c, core::Nanos initial_ns) {
  c.reopen = {initial_ns, core::kNanosPerSecond};
  return c;
}

// --- ReconnectBackoff --------------------------------------------------------------------

TEST(ReconnectBackoff, DoublesTheWaitAfterEachFailureUpToTheMaximum) {
  core::ManualClock clock(1000);
  ReconnectBackoff b(clock, {100, 350});
  EXPECT_TRUE(b.may_attempt());
  b.failed();
  EXPECT_FALSE(b.may_attempt());
  clock.advance(99);
  EXPECT_FALSE(b.may_attempt());
  clock.advance(1);
  EXPECT_TRUE(b.may_attempt());
  b.failed();  // now waits 200
  clock.advance(199);
  EXPECT_FALSE(b.may_attempt());
  clock.advance(1);
  EXPECT_TRUE(b.may_attempt());
  b.failed();  // 400 capped to 350
  EXPECT_EQ(b.next_attempt_ns(), clock.now_ns() + 350);
  b.failed();
  EXPECT_EQ(b.next_attempt_ns(), clock.now_ns() + 350);
  EXPECT_EQ(b.failures(), 4u);
}

TEST(ReconnectBackoff, ASuccessResetsToTheInitialWait) {
  core::ManualClock clock;
  ReconnectBackoff b(clock, {100, 1000});
  b.failed();
  b.failed();
  b.succeeded();
  EXPECT_TRUE(b.may_attempt());
  EXPECT_EQ(b.failures(), 0u);
  b.failed();
  EXPECT_EQ(b.next_attempt_ns(), clock.now_ns() + 100);
}

// --- Error paths (no device needed) ---------------------------------------------------------

TEST(V4l2Camera, AMissingDeviceNodeIsDisconnectedAndNamesThePath) {
  core::ManualClock clock;
  V4l2Camera cam(clock, config("/nonexistent/video7"));
  const core::Status s = cam.start();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kDisconnected);
  EXPECT_EQ(s.error().os_errno, ENOENT);
  EXPECT_THAT(s.error().message, HasSubstr("/nonexistent/video7: no such device node"));
  EXPECT_FALSE(cam.streaming());
}

TEST(V4l2Camera, DevNullIsNotAV4l2CaptureDevice) {
  core::ManualClock clock;
  V4l2Camera cam(clock, config("/dev/null"));
  const core::Status s = cam.start();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kNotSupported);
  EXPECT_THAT(s.error().message, HasSubstr("/dev/null: not a V4L2 capture device"));
}

TEST(V4l2Camera, ARegularFileIsNotAV4l2CaptureDevice) {
  const std::string path = test::unique_temp_path("not_a_camera").string();
  std::ofstream(path) << "hello";
  const V4l2Probe p = describe(path);
  EXPECT_FALSE(p.ok);
  EXPECT_EQ(p.error, ErrorCode::kNotSupported);
  EXPECT_THAT(p.message, HasSubstr(path + ": not a V4L2 capture device"));
  std::filesystem::remove(path);
}

TEST(V4l2Camera, StartAfterAFailureWaitsOutTheBackOffOnTheInjectedClock) {
  core::ManualClock clock;
  V4l2Camera cam(clock, with_backoff(config("/nonexistent/video7"), 100 * core::kNanosPerMilli));
  ASSERT_FALSE(cam.start().ok());
  const core::Status waiting = cam.start();
  ASSERT_FALSE(waiting.ok());
  EXPECT_EQ(waiting.error().code, ErrorCode::kDisconnected);
  EXPECT_THAT(waiting.error().message, HasSubstr("next reopen attempt in 100 ms"));
  EXPECT_EQ(cam.backoff().failures(), 1u);  // the waiting call made no attempt
  clock.advance(100 * core::kNanosPerMilli);
  const core::Status again = cam.start();
  EXPECT_THAT(again.error().message, HasSubstr("no such device node"));
  EXPECT_EQ(cam.backoff().failures(), 2u);
}

TEST(V4l2Camera, CaptureBeforeStartIsStopped) {
  core::ManualClock clock;
  V4l2Camera cam(clock, V4l2CameraConfig{});
  std::vector<std::uint8_t> frame(cam.format().frame_bytes());
  const core::Result<FrameInfo> r = cam.capture(frame, 0);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kStopped);
}

TEST(V4l2Camera, MjpegWithoutADecoderIsRefusedWithTheReason) {
  core::ManualClock clock;
  V4l2CameraConfig c = config("/dev/null");
  c.format = PixelFormat::kMjpeg;
  V4l2Camera cam(clock, c);
  const core::Status s = cam.start();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kNotSupported);
  EXPECT_THAT(s.error().message, HasSubstr("MJPEG capture needs an MJPEG decoder"));
  EXPECT_THAT(s.error().message, HasSubstr("YUYV"));
}

// --- unpack_frame: what capture() does with one dequeued buffer ------------------------------

TEST(V4l2UnpackFrame, CopiesYuyvRowsDroppingTheDriversLinePadding) {
  const std::uint32_t w = 4, h = 3, stride = 12;  // 8 bytes a row + 4 of padding
  std::vector<std::uint8_t> src(stride * h, 0xEE);
  for (std::uint32_t y = 0; y < h; ++y) {
    for (std::uint32_t i = 0; i < w * 2; ++i)
      src[y * stride + i] = static_cast<std::uint8_t>(y * 16 + i);
  }
  std::vector<std::uint8_t> out(w * h * 2);
  ASSERT_TRUE(unpack_frame({PixelFormat::kYuyv, w, h, stride}, src, nullptr, out).ok());
  for (std::uint32_t y = 0; y < h; ++y) {
    for (std::uint32_t i = 0; i < w * 2; ++i) {
      EXPECT_EQ(out[y * w * 2 + i], y * 16 + i);
    }
  }
}

TEST(V4l2UnpackFrame, AShortYuyvBufferIsBadData) {
  std::vector<std::uint8_t> src(4 * 3 * 2 - 1);
  std::vector<std::uint8_t> out(4 * 3 * 2);
  const core::Status s = unpack_frame({PixelFormat::kYuyv, 4, 3, 0}, src, nullptr, out);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kBadData);
  EXPECT_THAT(s.error().message, HasSubstr("shorter than the format"));
}

TEST(V4l2UnpackFrame, MjpegWithoutADecoderIsNotSupported) {
  std::vector<std::uint8_t> src{0xFF, 0xD8, 0xFF, 0xD9};
  std::vector<std::uint8_t> out(4 * 3 * 2);
  const core::Status s = unpack_frame({PixelFormat::kMjpeg, 4, 3, 0}, src, nullptr, out);
  EXPECT_EQ(s.error().code, ErrorCode::kNotSupported);
}

TEST(V4l2Discovery, ListsVideoNodesInNumericOrderAndNothingElse) {
  const std::filesystem::path dir = test::unique_temp_path("fake_dev");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (const char* name : {"video10", "video2", "video0", "videoX", "media0", "video"}) {
    std::ofstream(dir / name) << "";
  }
  const std::vector<std::string> found = list_devices(dir.string());
  EXPECT_EQ(found, (std::vector<std::string>{dir.string() + "/video0", dir.string() + "/video2",
                                             dir.string() + "/video10"}));
  EXPECT_TRUE(list_devices("/nonexistent").empty());
  std::filesystem::remove_all(dir);
}

TEST(V4l2Discovery, FourccTextIsTheFourCharacters) {
  EXPECT_EQ(fourcc_to_string(V4L2_PIX_FMT_YUYV), "YUYV");
  EXPECT_EQ(fourcc_to_string(V4L2_PIX_FMT_MJPEG), "MJPG");
  EXPECT_EQ(fourcc_to_string(V4L2_PIX_FMT_GREY), "GREY");
}

// --- Against vivid ------------------------------------------------------------------------

// The first vivid capture node, or nothing (then the test skips).
std::optional<std::string> vivid_node() {
  for (const std::string& path : list_devices()) {
    const V4l2Probe p = describe(path);
    if (p.ok && p.info.driver == "vivid") return path;
  }
  return std::nullopt;
}

#define REQUIRE_VIVID(path)                                                               \
  if (!test::kOwnDevices) GTEST_SKIP() << test::kSharedDeviceSkip;                        \
  const std::optional<std::string> path##_opt = vivid_node();                             \
  if (!path##_opt) GTEST_SKIP() << "no vivid capture device (the kernel tier loads one)"; \
  const std::string& path = *path##_opt

// Finds a driver-private control by (part of) its name, e.g. vivid's "Disconnect".
std::optional<std::uint32_t> control_named(int fd, const std::string& part) {
  v4l2_queryctrl q{};
  q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
  while (::ioctl(fd, VIDIOC_QUERYCTRL, &q) == 0) {
    const std::string name(reinterpret_cast<const char*>(q.name));
    if (name.find(part) != std::string::npos) return q.id;
    q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
  }
  return std::nullopt;
}

// Sets a control through a file handle of its own, closed before returning (vivid
// reconnects a "disconnected" device only when every handle is closed).
bool set_vivid_control(const std::string& path, const std::string& name, std::int32_t value) {
  UniqueFd fd(::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC));
  if (!fd) return false;
  const std::optional<std::uint32_t> id = control_named(fd.get(), name);
  if (!id) return false;
  v4l2_control c{*id, value};
  return ::ioctl(fd.get(), VIDIOC_S_CTRL, &c) == 0;
}

TEST(V4l2OnVivid, DescribeListsYuyvWithSizesAndFrameRates) {
  REQUIRE_VIVID(path);
  const V4l2Probe p = describe(path);
  ASSERT_TRUE(p.ok) << p.message;
  EXPECT_EQ(p.info.path, path);
  EXPECT_NE(p.info.device_caps & V4L2_CAP_STREAMING, 0u);
  const auto yuyv = std::find_if(p.info.formats.begin(), p.info.formats.end(),
                                 [](const V4l2FormatInfo& f) { return f.fourcc_text == "YUYV"; });
  ASSERT_NE(yuyv, p.info.formats.end());
  EXPECT_TRUE(yuyv->supported);
  EXPECT_FALSE(yuyv->compressed);
  const auto vga = std::find_if(yuyv->sizes.begin(), yuyv->sizes.end(), [](const V4l2FrameSize& s) {
    return s.width == 640 && s.height == 480;
  });
  ASSERT_NE(vga, yuyv->sizes.end()) << "vivid's webcam input offers 640 x 480";
  EXPECT_FALSE(vga->rates.empty());
  EXPECT_GE(vga->max_fps, 25.0);
  EXPECT_GT(vga->min_fps, 0.0);
}

TEST(V4l2OnVivid, CapturesFramesWithIncreasingMonotonicTimestamps) {
  REQUIRE_VIVID(path);
  // The fastest rate vivid lists for 640 x 480 (it offers fewer at larger sizes).
  const V4l2Probe p = describe(path);
  ASSERT_TRUE(p.ok) << p.message;
  std::uint32_t fps = 0;
  for (const V4l2FormatInfo& f : p.info.formats) {
    for (const V4l2FrameSize& size : f.sizes) {
      if (f.fourcc_text == "YUYV" && size.width == 640 && size.height == 480) {
        fps = static_cast<std::uint32_t>(std::lround(size.max_fps));
      }
    }
  }
  ASSERT_GT(fps, 0u);
  const core::MonotonicClock clock;
  V4l2Camera cam(clock, config(path, 640, 480, fps));
  const core::Nanos before = clock.now_ns();
  const core::Status s = cam.start();
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(cam.format().width, 640u);
  EXPECT_EQ(cam.format().fps, fps);
  EXPECT_GE(cam.buffer_count(), 2u);
  std::vector<std::uint8_t> frame(cam.format().frame_bytes());
  core::Nanos last_stamp = 0;
  std::uint32_t last_sequence = 0;
  for (int i = 0; i < 8; ++i) {
    std::fill(frame.begin(), frame.end(), std::uint8_t{0});
    const core::Result<FrameInfo> r = cam.capture(frame, kFrameWait);
    ASSERT_TRUE(r.ok()) << r.error().message;
    const core::Nanos after = clock.now_ns();
    // On the monotonic clock (a realtime stamp would be decades off). vivid stamps the
    // frame's nominal end, which can run a little ahead of when it is delivered.
    EXPECT_GE(r->stamp_ns, before);
    EXPECT_LE(r->stamp_ns, after + 100 * core::kNanosPerMilli);
    if (i > 0) {
      EXPECT_GT(r->stamp_ns, last_stamp);
      EXPECT_GT(r->sequence, last_sequence);
    }
    last_stamp = r->stamp_ns;
    last_sequence = r->sequence;
    EXPECT_EQ(r->bytes_used, frame.size());
    // vivid draws colour bars: a frame of one value would mean nothing was copied.
    EXPECT_NE(std::count(frame.begin(), frame.end(), frame[0]),
              static_cast<std::ptrdiff_t>(frame.size()));
  }
  EXPECT_EQ(cam.counters().frames, 8u);
  EXPECT_EQ(cam.counters().unstamped_frames, 0u);
  cam.stop();
  EXPECT_FALSE(cam.streaming());
}

TEST(V4l2OnVivid, StopsAndStartsAgainOnTheSameNode) {
  REQUIRE_VIVID(path);
  const core::MonotonicClock clock;
  V4l2Camera cam(clock, config(path, 320, 180, 30));
  std::vector<std::uint8_t> frame(320 * 180 * 2);
  for (int round = 0; round < 3; ++round) {
    const core::Status s = cam.start();
    ASSERT_TRUE(s.ok()) << "round " << round << ": " << s.error().message;
    const core::Result<FrameInfo> r = cam.capture(frame, kFrameWait);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->width, 320u);
    cam.stop();
  }
  // A second camera on the node now works: the first released its buffers.
  V4l2Camera other(clock, config(path, 320, 180, 30));
  const core::Status s = other.start();
  EXPECT_TRUE(s.ok()) << s.error().message;
}

TEST(V4l2OnVivid, ASizeTheDeviceDoesNotOfferIsNotSupported) {
  REQUIRE_VIVID(path);
  const core::MonotonicClock clock;
  V4l2Camera cam(clock, config(path, 1000, 1000));
  const core::Status s = cam.start();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kNotSupported);
  EXPECT_THAT(s.error().message, HasSubstr("does not capture 1000 x 1000 YUYV"));
}

TEST(V4l2OnVivid, ControlsTheDeviceLacksAreReportedAndTheOthersApplied) {
  REQUIRE_VIVID(path);
  const core::MonotonicClock clock;
  V4l2Camera cam(clock, config(path, 640, 480));
  ASSERT_TRUE(cam.start().ok());
  const ExposureControls wanted{false, 50, false, 4000, 42};
  const core::Status s = cam.set_controls(wanted);
  // What the device has decides what must be reported missing.
  const auto has = [&](std::uint32_t id) {
    v4l2_queryctrl q{};
    q.id = id;
    return ::ioctl(cam.fd(), VIDIOC_QUERYCTRL, &q) == 0;
  };
  std::uint32_t expect_missing = 0;
  if (!has(V4L2_CID_EXPOSURE_AUTO)) expect_missing |= kMissingExposureAuto;
  if (!has(V4L2_CID_EXPOSURE_ABSOLUTE)) expect_missing |= kMissingExposureAbsolute;
  if (!has(V4L2_CID_AUTO_WHITE_BALANCE)) expect_missing |= kMissingAutoWhiteBalance;
  if (!has(V4L2_CID_WHITE_BALANCE_TEMPERATURE)) expect_missing |= kMissingWhiteBalanceTemperature;
  if (!has(V4L2_CID_GAIN)) expect_missing |= kMissingGain;
  EXPECT_EQ(cam.missing_controls(), expect_missing);
  if (expect_missing == 0) {
    EXPECT_TRUE(s.ok()) << s.error().message;
  } else {
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, ErrorCode::kNotSupported);
    EXPECT_THAT(s.error().message, HasSubstr("the others were applied"));
  }
  ASSERT_TRUE(has(V4L2_CID_GAIN)) << "vivid has a gain control";
  v4l2_control gain{V4L2_CID_GAIN, 0};
  ASSERT_EQ(::ioctl(cam.fd(), VIDIOC_G_CTRL, &gain), 0);
  EXPECT_EQ(gain.value, 42);
  // Streaming goes on.
  std::vector<std::uint8_t> frame(cam.format().frame_bytes());
  const core::Result<FrameInfo> r = cam.capture(frame, kFrameWait);
  EXPECT_TRUE(r.ok()) << r.error().message;
}

TEST(V4l2OnVivid, AFrameFlaggedErrorIsBadDataSkippedAndCounted) {
  REQUIRE_VIVID(path);
  const core::MonotonicClock clock;
  V4l2Camera cam(clock, config(path, 320, 180));
  ASSERT_TRUE(cam.start().ok());
  std::vector<std::uint8_t> frame(cam.format().frame_bytes());
  ASSERT_TRUE(cam.capture(frame, kFrameWait).ok());
  ASSERT_TRUE(set_vivid_control(path, "BUF_FLAG_ERROR", 1))
      << "vivid's 'Inject V4L2_BUF_FLAG_ERROR' control";
  bool saw_bad = false;
  for (int i = 0; i < 10 && !saw_bad; ++i) {
    const core::Result<FrameInfo> r = cam.capture(frame, kFrameWait);
    if (!r.ok()) {
      ASSERT_EQ(r.error().code, ErrorCode::kBadData) << r.error().message;
      saw_bad = true;
    }
  }
  EXPECT_TRUE(saw_bad);
  EXPECT_EQ(cam.counters().error_frames, 1u);
  const core::Result<FrameInfo> next = cam.capture(frame, kFrameWait);
  EXPECT_TRUE(next.ok()) << next.error().message;
}

TEST(V4l2OnVivid, AnUnpluggedCameraIsDisconnectedAndStartReopensItAfterTheBackOff) {
  REQUIRE_VIVID(path);
  core::ManualClock clock;  // the back-off's clock; frames are stamped by the driver
  V4l2Camera cam(clock, with_backoff(config(path, 320, 180), 200 * core::kNanosPerMilli));
  ASSERT_TRUE(cam.start().ok());
  std::vector<std::uint8_t> frame(cam.format().frame_bytes());
  ASSERT_TRUE(cam.capture(frame, kFrameWait).ok());
  // vivid's "Disconnect" acts like a USB unplug until every handle is closed.
  ASSERT_TRUE(set_vivid_control(path, "Disconnect", 1));
  core::Result<FrameInfo> r = cam.capture(frame, kFrameWait);
  for (int i = 0; i < 3 && r.ok(); ++i) r = cam.capture(frame, kFrameWait);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kDisconnected) << r.error().message;
  EXPECT_FALSE(cam.streaming());
  EXPECT_EQ(cam.counters().disconnects, 1u);
  const core::Result<FrameInfo> gone = cam.capture(frame, 0);
  EXPECT_EQ(gone.error().code, ErrorCode::kDisconnected);

  const core::Status early = cam.start();
  ASSERT_FALSE(early.ok());
  EXPECT_THAT(early.error().message, HasSubstr("next reopen attempt"));
  clock.advance(200 * core::kNanosPerMilli);
  const core::Status s = cam.start();
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(cam.counters().reopens, 1u);
  const core::Result<FrameInfo> back = cam.capture(frame, kFrameWait);
  EXPECT_TRUE(back.ok()) << back.error().message;
}

}  // namespace
}  // namespace ge::hal::linux_hal
