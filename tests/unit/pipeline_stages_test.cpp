// The capture, preprocess and sink stages on the mock camera: hand-off policies, counting,
// and the hot-path rule (no allocation in steady state). The stages are stepped by hand on
// one thread with a manual clock, so every test is deterministic; the last test runs them on
// the stage runner's threads (and under ThreadSanitizer in the tsan preset).

#include <gtest/gtest.h>

#include <memory>

#include "hal/mock/mock_camera.hpp"
#include "host/core/clock.hpp"
#include "host/core/frame_mailbox.hpp"
#include "host/core/frame_pool.hpp"
#include "host/core/spsc_ring.hpp"
#include "host/core/stage_runner.hpp"
#include "host/pipeline/capture_stage.hpp"
#include "host/pipeline/frame_record.hpp"
#include "host/pipeline/preprocess_stage.hpp"
#include "host/pipeline/sink_stage.hpp"
#include "host/vision/yuyv_preprocess.hpp"
#include "tests/support/alloc_guard.hpp"

namespace ge::pipeline {
namespace {

using core::StepResult;

constexpr core::Nanos kFramePeriod = 33 * core::kNanosPerMilli;

struct Rig {
  explicit Rig(std::size_t pool_size = 6, std::uint32_t cam_w = 640, std::uint32_t cam_h = 480,
               std::uint64_t max_frames = 0)
      : camera(clock, hal::CameraFormat{cam_w, cam_h, hal::PixelFormat::kYuyv, 30}),
        pool(pool_size, [this](std::size_t) { return FrameRecord(geometry); }),
        ring(4),
        capture(camera, pool, mailbox, 0, max_frames),
        preprocess(geometry, pool, mailbox, ring, clock),
        sink(pool, ring, clock) {
    EXPECT_TRUE(camera.start().ok());
  }
  core::ManualClock clock{1'000'000};
  FrameGeometry geometry{640, 480, 2};
  hal::mock::MockCamera camera;
  core::FramePool<FrameRecord> pool;
  core::FrameMailbox mailbox;
  core::SpscRing<core::FrameHandle> ring;
  CaptureStage capture;
  PreprocessStage preprocess;
  SinkStage sink;

  void one_frame() {
    ASSERT_EQ(capture.step(), StepResult::kWorked);
    ASSERT_EQ(preprocess.step(), StepResult::kWorked);
    ASSERT_EQ(sink.step(), StepResult::kWorked);
    clock.advance(kFramePeriod);
  }
};

TEST(PipelineStages, AFrameTravelsFromCameraToSinkConverted) {
  Rig rig;
  rig.one_frame();
  ASSERT_TRUE(rig.sink.last_frame().valid());
  const FrameRecord& rec = rig.pool[rig.sink.last_frame()];
  EXPECT_EQ(rec.info.width, 640u);
  EXPECT_EQ(rec.working_width(), 320);
  // The planes hold what the kernel makes of the captured bytes.
  std::vector<std::uint8_t> planes(320 * 240 * 4);
  auto plane = [&](int i) {
    return vision::PlaneView{planes.data() + i * 320 * 240, 320, 240, 320};
  };
  vision::yuyv_to_planes({rec.raw.data(), 640, 480, 1280}, 2,
                         {plane(0), plane(1), plane(2), plane(3), {}, {}});
  const vision::ConstPlaneView r = rec.plane(FrameRecord::Plane::kR);
  EXPECT_TRUE(std::equal(r.data, r.data + 320 * 240, planes.data() + 320 * 240));
  EXPECT_EQ(rig.sink.frames(), 1u);
}

TEST(PipelineStages, SteadyStateFramesMakeNoAllocation) {
  Rig rig;
  for (int i = 0; i < 10; ++i) rig.one_frame();  // warm-up
  ge::test::expect_no_allocations(
      [&] {
        for (int i = 0; i < ge::test::steady_state_frames(1000); ++i) rig.one_frame();
      },
      "capture + preprocess + sink over 1000 frames");
  EXPECT_EQ(rig.sink.frames(), 10u + static_cast<unsigned>(ge::test::steady_state_frames(1000)));
}

TEST(PipelineStages, FreshestFrameWinsWhenPreprocessFallsBehind) {
  Rig rig;
  ASSERT_EQ(rig.capture.step(), StepResult::kWorked);  // sequence 0
  rig.clock.advance(kFramePeriod);
  ASSERT_EQ(rig.capture.step(), StepResult::kWorked);  // sequence 1 displaces 0
  EXPECT_EQ(rig.capture.counters().displaced, 1u);
  EXPECT_EQ(rig.capture.stats().snapshot().drops, 1u);
  ASSERT_EQ(rig.preprocess.step(), StepResult::kWorked);
  ASSERT_EQ(rig.sink.step(), StepResult::kWorked);
  EXPECT_EQ(rig.pool[rig.sink.last_frame()].info.sequence, 1u);
  // The displaced frame went back to the pool: only the sink's frame is in use.
  EXPECT_EQ(rig.pool.free_approx(), rig.pool.capacity() - 1);
}

TEST(PipelineStages, FullOutputRingDropsAndReleasesTheFrame) {
  Rig rig;
  for (int i = 0; i < 5; ++i) {  // ring capacity 4; the sink does not run
    ASSERT_EQ(rig.capture.step(), StepResult::kWorked);
    ASSERT_EQ(rig.preprocess.step(), StepResult::kWorked);
    rig.clock.advance(kFramePeriod);
  }
  EXPECT_EQ(rig.preprocess.stats().snapshot().drops, 1u);
  EXPECT_EQ(rig.pool.free_approx(), rig.pool.capacity() - 4);
}

TEST(PipelineStages, EmptyPoolIsCountedOncePerEpisodeAndRecovers) {
  Rig rig(2);
  for (int i = 0; i < 2; ++i) {  // both slots end up in the ring
    ASSERT_EQ(rig.capture.step(), StepResult::kWorked);
    ASSERT_EQ(rig.preprocess.step(), StepResult::kWorked);
  }
  EXPECT_EQ(rig.capture.step(), StepResult::kIdle);
  EXPECT_EQ(rig.capture.step(), StepResult::kIdle);
  EXPECT_EQ(rig.capture.counters().pool_empty, 1u);
  ASSERT_EQ(rig.sink.step(), StepResult::kWorked);  // keeps one, nothing freed yet
  ASSERT_EQ(rig.sink.step(), StepResult::kWorked);  // releases the first
  EXPECT_EQ(rig.capture.step(), StepResult::kWorked);
}

TEST(PipelineStages, FrameOfTheWrongSizeIsRejectedNotRead) {
  Rig rig(4, 320, 240);  // the camera delivers 320x240, the pipeline expects 640x480
  ASSERT_EQ(rig.capture.step(), StepResult::kWorked);  // fits in the larger slot
  ASSERT_EQ(rig.preprocess.step(), StepResult::kWorked);
  EXPECT_EQ(rig.preprocess.rejected_frames(), 1u);
  EXPECT_EQ(rig.preprocess.stats().snapshot().errors, 1u);
  EXPECT_EQ(rig.sink.step(), StepResult::kIdle);  // nothing was passed on
  EXPECT_EQ(rig.pool.free_approx(), rig.pool.capacity());
}

TEST(PipelineStages, CameraErrorsAreCountedAndTheStageCarriesOn) {
  Rig rig;
  ASSERT_TRUE(rig.camera.faults().fail(core::ErrorCode::kIo, 2).ok());
  EXPECT_EQ(rig.capture.step(), StepResult::kIdle);
  EXPECT_EQ(rig.capture.step(), StepResult::kIdle);
  EXPECT_EQ(rig.capture.counters().device_errors, 2u);
  EXPECT_EQ(rig.capture.last_error().code, core::ErrorCode::kIo);
  EXPECT_EQ(rig.pool.free_approx(), rig.pool.capacity());  // slots went back
  rig.one_frame();
}

TEST(PipelineStages, DroppedCameraFramesAreIgnoredNotErrors) {
  Rig rig;
  ASSERT_TRUE(rig.camera.faults().drop(1).ok());
  EXPECT_EQ(rig.capture.step(), StepResult::kIdle);
  EXPECT_EQ(rig.capture.counters().device_errors, 0u);
  rig.one_frame();
}

TEST(PipelineStages, FrameBudgetFinishesTheSource) {
  Rig rig(6, 640, 480, 3);
  for (int i = 0; i < 3; ++i) rig.one_frame();
  EXPECT_EQ(rig.capture.step(), StepResult::kFinished);
}

TEST(PipelineStages, RunnerThreadsProcessEveryFrameOrCountIt) {
  core::MonotonicClock clock;
  FrameGeometry geometry{640, 480, 2};
  hal::mock::MockCamera camera(clock, hal::CameraFormat{640, 480, hal::PixelFormat::kYuyv, 30});
  ASSERT_TRUE(camera.start().ok());
  core::FramePool<FrameRecord> pool(6, [&](std::size_t) { return FrameRecord(geometry); });
  core::FrameMailbox mailbox;
  core::SpscRing<core::FrameHandle> ring(4);
  CaptureStage capture(camera, pool, mailbox, 0, 300);
  PreprocessStage preprocess(geometry, pool, mailbox, ring, clock);
  SinkStage sink(pool, ring, clock);
  core::StageRunner runner(clock, [](std::string_view) {});
  runner.add_group({"capture"}, {&capture});
  runner.add_group({"process"}, {&preprocess, &sink});
  ASSERT_TRUE(runner.start().ok());
  runner.join();
  EXPECT_EQ(capture.captured(), 300u);
  // Every captured frame either reached the sink or was counted as displaced or dropped.
  EXPECT_EQ(sink.frames() + capture.counters().displaced + preprocess.stats().snapshot().drops,
            300u);
  EXPECT_GT(sink.frames(), 0u);
  EXPECT_EQ(pool.free_approx(), pool.capacity() - 1);  // the sink keeps the newest
}

}  // namespace
}  // namespace ge::pipeline
