// MockCamera: YUYV test scene, injected clock, pacing, and every fault kind.
#include "hal/mock/mock_camera.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "hal/mock/test_scene.hpp"
#include "tests/support/alloc_guard.hpp"

namespace ge::hal::mock {
namespace {

using core::ErrorCode;
using core::kNanosPerMilli;
using core::ManualClock;

constexpr CameraFormat kQvga{320, 240, PixelFormat::kYuyv, 30};
constexpr core::Nanos kPeriodNs = 33 * kNanosPerMilli;

class MockCameraTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(camera_.start().ok()); }

  core::Result<FrameInfo> capture() { return camera_.capture(frame_, 0); }
  std::vector<std::uint8_t> rendered(std::uint32_t scene) const {
    std::vector<std::uint8_t> out(kQvga.frame_bytes());
    render_test_scene(kQvga, scene, out);
    return out;
  }

  ManualClock clock_{1'000 * kNanosPerMilli};
  MockCamera camera_{clock_, kQvga};
  std::vector<std::uint8_t> frame_ = std::vector<std::uint8_t>(kQvga.frame_bytes());
};

TEST(MockCameraLifecycle, CaptureBeforeStartIsStopped) {
  ManualClock clock;
  MockCamera camera(clock, kQvga);
  std::vector<std::uint8_t> frame(kQvga.frame_bytes());
  EXPECT_EQ(camera.capture(frame, 0).error().code, ErrorCode::kStopped);
}

TEST_F(MockCameraTest, CaptureAfterStopIsStopped) {
  camera_.stop();
  EXPECT_FALSE(camera_.streaming());
  EXPECT_EQ(capture().error().code, ErrorCode::kStopped);
}

TEST_F(MockCameraTest, StopIsIdempotent) {
  camera_.stop();
  camera_.stop();
  EXPECT_FALSE(camera_.streaming());
}

TEST(MockCameraLifecycle, StartRejectsMjpeg) {
  ManualClock clock;
  MockCamera camera(clock, CameraFormat{320, 240, PixelFormat::kMjpeg, 30});
  EXPECT_EQ(camera.start().error().code, ErrorCode::kNotSupported);
}

TEST(MockCameraLifecycle, StartRejectsOddWidth) {
  ManualClock clock;
  MockCamera camera(clock, CameraFormat{321, 240, PixelFormat::kYuyv, 30});
  EXPECT_EQ(camera.start().error().code, ErrorCode::kInvalidArgument);
}

TEST_F(MockCameraTest, CaptureIntoTooSmallBufferIsInvalidArgument) {
  std::vector<std::uint8_t> small(kQvga.frame_bytes() - 1);
  EXPECT_EQ(camera_.capture(small, 0).error().code, ErrorCode::kInvalidArgument);
}

TEST_F(MockCameraTest, FrameInfoDescribesFormatAndClock) {
  const auto info = capture();
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->stamp_ns, clock_.now_ns());
  EXPECT_EQ(info->width, kQvga.width);
  EXPECT_EQ(info->height, kQvga.height);
  EXPECT_EQ(info->format, PixelFormat::kYuyv);
  EXPECT_EQ(info->bytes_used, kQvga.frame_bytes());
}

TEST_F(MockCameraTest, SequenceCountsFramesFromStart) {
  for (std::uint32_t i = 0; i < 3; ++i) {
    const auto info = capture();
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(info->sequence, i);
  }
}

TEST_F(MockCameraTest, RestartResetsSequenceButTheSceneKeepsMoving) {
  ASSERT_TRUE(capture().ok());
  ASSERT_TRUE(capture().ok());
  camera_.stop();
  ASSERT_TRUE(camera_.start().ok());
  const auto info = capture();
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->sequence, 0u);
  EXPECT_EQ(frame_, rendered(2));
}

TEST_F(MockCameraTest, FrameIsTheTestSceneForItsIndex) {
  ASSERT_TRUE(capture().ok());
  EXPECT_EQ(frame_, rendered(0));
  ASSERT_TRUE(capture().ok());
  EXPECT_EQ(frame_, rendered(1));
}

TEST_F(MockCameraTest, ConsecutiveFramesDiffer) {
  ASSERT_TRUE(capture().ok());
  const std::vector<std::uint8_t> first = frame_;
  ASSERT_TRUE(capture().ok());
  EXPECT_NE(frame_, first);
}

TEST_F(MockCameraTest, SetControlsIsRecorded) {
  ExposureControls controls;
  controls.exposure_100us = 250;
  controls.white_balance_k = 5000;
  ASSERT_TRUE(camera_.set_controls(controls).ok());
  EXPECT_EQ(camera_.controls().exposure_100us, 250);
  EXPECT_EQ(camera_.controls().white_balance_k, 5000);
  EXPECT_EQ(camera_.controls_set_count(), 1u);
}

TEST_F(MockCameraTest, TimeoutIsIgnoredAndNothingWaits) {
  const core::Nanos before = clock_.now_ns();
  ASSERT_TRUE(camera_.capture(frame_, 10 * core::kNanosPerSecond).ok());
  EXPECT_EQ(clock_.now_ns(), before);
}

// --- pacing -------------------------------------------------------------------------------

class PacedMockCameraTest : public MockCameraTest {
 protected:
  void SetUp() override { ASSERT_TRUE(paced_.start().ok()); }
  MockCamera paced_{clock_, kQvga, kPeriodNs};
};

TEST_F(PacedMockCameraTest, FirstCaptureAfterStartDeliversAtOnce) {
  EXPECT_TRUE(paced_.capture(frame_, 0).ok());
}

TEST_F(PacedMockCameraTest, CaptureBeforeThePeriodElapsedWouldBlock) {
  ASSERT_TRUE(paced_.capture(frame_, 0).ok());
  clock_.advance(kPeriodNs - 1);
  EXPECT_EQ(paced_.capture(frame_, 0).error().code, ErrorCode::kWouldBlock);
}

TEST_F(PacedMockCameraTest, CaptureOnceThePeriodElapsedDelivers) {
  ASSERT_TRUE(paced_.capture(frame_, 0).ok());
  clock_.advance(kPeriodNs);
  const auto info = paced_.capture(frame_, 0);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->sequence, 1u);
}

TEST_F(PacedMockCameraTest, EarlyCaptureConsumesNoFrame) {
  ASSERT_TRUE(paced_.capture(frame_, 0).ok());
  EXPECT_FALSE(paced_.capture(frame_, 0).ok());
  EXPECT_EQ(paced_.frames_produced(), 1u);
}

// --- faults -------------------------------------------------------------------------------

TEST_F(MockCameraTest, DroppedFrameWouldBlockAndLeavesASequenceGap) {
  ASSERT_TRUE(camera_.faults().drop(1, 1).ok());
  ASSERT_TRUE(capture().ok());
  EXPECT_EQ(capture().error().code, ErrorCode::kWouldBlock);
  const auto info = capture();
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->sequence, 2u);
  EXPECT_EQ(frame_, rendered(2));
}

TEST_F(MockCameraTest, DelayedFrameStampLagsTheClock) {
  ASSERT_TRUE(camera_.faults().delay(40 * kNanosPerMilli).ok());
  const auto info = capture();
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->stamp_ns, clock_.now_ns() - 40 * kNanosPerMilli);
  EXPECT_EQ(frame_, rendered(0));
}

TEST_F(MockCameraTest, StuckCameraRepeatsTheLastFrameWithFreshStampAndSequence) {
  ASSERT_TRUE(capture().ok());
  const std::vector<std::uint8_t> last = frame_;
  ASSERT_TRUE(camera_.faults().stick().ok());
  for (std::uint32_t i = 1; i <= 5; ++i) {
    clock_.advance(kPeriodNs);
    const auto info = capture();
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(frame_, last);
    EXPECT_EQ(info->stamp_ns, clock_.now_ns());
    EXPECT_EQ(info->sequence, i);
  }
}

TEST_F(MockCameraTest, StuckBeforeAnyFrameFreezesOnTheFirst) {
  ASSERT_TRUE(camera_.faults().stick().ok());
  ASSERT_TRUE(capture().ok());
  ASSERT_TRUE(capture().ok());
  EXPECT_EQ(frame_, rendered(0));
}

TEST_F(MockCameraTest, UnstickResumesTheMovingScene) {
  ASSERT_TRUE(camera_.faults().stick().ok());
  ASSERT_TRUE(capture().ok());
  ASSERT_TRUE(capture().ok());
  camera_.faults().unstick();
  ASSERT_TRUE(capture().ok());
  EXPECT_EQ(frame_, rendered(2));
}

TEST_F(MockCameraTest, InjectedErrorIsReturnedForTheNextNCalls) {
  ASSERT_TRUE(camera_.faults().fail(ErrorCode::kBadData, 2).ok());
  EXPECT_EQ(capture().error().code, ErrorCode::kBadData);
  EXPECT_EQ(capture().error().code, ErrorCode::kBadData);
  EXPECT_TRUE(capture().ok());
}

TEST_F(MockCameraTest, InjectedErrorConsumesNoFrame) {
  ASSERT_TRUE(camera_.faults().fail(ErrorCode::kBadData).ok());
  ASSERT_FALSE(capture().ok());
  const auto info = capture();
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->sequence, 0u);
  EXPECT_EQ(frame_, rendered(0));
}

TEST(MockCameraLifecycle, AFaultFallingOnACaptureBeforeStartIsUsedUp) {
  ManualClock clock;
  MockCamera camera(clock, kQvga);
  std::vector<std::uint8_t> frame(kQvga.frame_bytes());
  ASSERT_TRUE(camera.faults().drop().ok());
  EXPECT_EQ(camera.capture(frame, 0).error().code, ErrorCode::kStopped);
  ASSERT_TRUE(camera.start().ok());
  EXPECT_TRUE(camera.capture(frame, 0).ok());
}

TEST_F(MockCameraTest, DisconnectedCameraFailsEveryCaptureUntilReconnect) {
  ASSERT_TRUE(camera_.faults().disconnect().ok());
  for (int i = 0; i < 3; ++i) EXPECT_EQ(capture().error().code, ErrorCode::kDisconnected);
  camera_.faults().reconnect();
  EXPECT_TRUE(capture().ok());
}

TEST_F(MockCameraTest, StartFailsWhileDisconnected) {
  camera_.stop();
  ASSERT_TRUE(camera_.faults().disconnect().ok());
  EXPECT_EQ(camera_.start().error().code, ErrorCode::kDisconnected);
  camera_.faults().reconnect();
  EXPECT_TRUE(camera_.start().ok());
}

TEST_F(MockCameraTest, DisconnectOutranksAnInjectedError) {
  ASSERT_TRUE(camera_.faults().fail(ErrorCode::kIo).ok());
  ASSERT_TRUE(camera_.faults().disconnect().ok());
  EXPECT_EQ(capture().error().code, ErrorCode::kDisconnected);
}

// --- real-time path -----------------------------------------------------------------------

TEST(MockCameraRealTime, CaptureMakesNoAllocationOver1000Frames) {
  constexpr CameraFormat kSmall{160, 120, PixelFormat::kYuyv, 30};
  ManualClock clock;
  MockCamera camera(clock, kSmall, kPeriodNs);
  ASSERT_TRUE(camera.start().ok());
  std::vector<std::uint8_t> frame(kSmall.frame_bytes());
  ASSERT_TRUE(camera.faults().stick(500).ok());  // exercise the stuck path too
  int delivered = 0;
  test::expect_no_allocations(
      [&] {
        for (int i = 0; i < 1000; ++i) {
          clock.advance(kPeriodNs);
          if (camera.capture(frame, 0).ok()) ++delivered;
        }
      },
      "MockCamera::capture");
  EXPECT_EQ(delivered, 1000);
}

}  // namespace
}  // namespace ge::hal::mock
