// The segmentation stage on mock-camera frames, and the seed lane (HMMR eq. 1 base points,
// the safe-region switch).

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hal/mock/mock_camera.hpp"
#include "hal/mock/test_scene.hpp"
#include "host/core/clock.hpp"
#include "host/core/frame_mailbox.hpp"
#include "host/core/frame_pool.hpp"
#include "host/core/latest_value.hpp"
#include "host/core/spsc_ring.hpp"
#include "host/pipeline/capture_stage.hpp"
#include "host/pipeline/preprocess_stage.hpp"
#include "host/pipeline/seed_lane.hpp"
#include "host/pipeline/segment_stage.hpp"
#include "tests/support/alloc_guard.hpp"

namespace ge::pipeline {
namespace {

using core::StepResult;

struct SegRig {
  SegRig()
      : camera(clock, hal::CameraFormat{640, 480, hal::PixelFormat::kYuyv, 30}),
        pool(6, [this](std::size_t) { return FrameRecord(geometry); }),
        capture(camera, pool, mailbox, 0),
        preprocess(geometry, pool, mailbox, a, clock),
        segment(geometry, pool, a, b, &seeds) {
    EXPECT_TRUE(camera.start().ok());
  }
  core::ManualClock clock{1};
  FrameGeometry geometry{640, 480, 2};
  hal::mock::MockCamera camera;
  core::FramePool<FrameRecord> pool;
  core::FrameMailbox mailbox;
  core::SpscRing<core::FrameHandle> a{4}, b{4};
  core::LatestValue<SeedState> seeds;
  CaptureStage capture;
  PreprocessStage preprocess;
  SegmentStage segment;

  // One frame through; the result is released so the pool never runs dry.
  void frame(FrameRecord* keep = nullptr) {
    ASSERT_EQ(capture.step(), StepResult::kWorked);
    ASSERT_EQ(preprocess.step(), StepResult::kWorked);
    ASSERT_EQ(segment.step(), StepResult::kWorked);
    core::FrameHandle* h = b.front();
    ASSERT_NE(h, nullptr);
    if (keep != nullptr) *keep = pool[*h];
    pool.release(*h);
    b.pop();
    clock.advance(33 * core::kNanosPerMilli);
  }
};

TEST(SegmentStage, MarksTheMockScenesFloorAndNotItsBox) {
  SegRig rig;
  FrameRecord rec(rig.geometry);
  rig.frame(&rec);
  ASSERT_TRUE(rec.floor_valid);
  const vision::ConstPlaneView m = rec.floor_mask();
  // Ground truth from the mock scene itself, at working resolution (every other pixel).
  std::uint64_t agree = 0, total = 0;
  const hal::CameraFormat fmt{640, 480, hal::PixelFormat::kYuyv, 30};
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 320; ++x) {
      const bool truth = hal::mock::test_scene_is_floor(fmt, 0, static_cast<std::uint32_t>(2 * x),
                                                        static_cast<std::uint32_t>(2 * y));
      agree += (m.row(y)[x] != 0) == truth;
      ++total;
    }
  EXPECT_GE(static_cast<double>(agree) / static_cast<double>(total), 0.97);
}

TEST(SegmentStage, SteadyStateFramesMakeNoAllocation) {
  SegRig rig;
  SeedState s;
  // Three points (the points' mode may run) and two obstacle points (the negative sample).
  s.ground_point_count = 3;
  s.ground_points[0] = {60, 200};
  s.ground_points[1] = {250, 220};
  s.ground_points[2] = {100, 215};
  s.obstacle_point_count = 2;
  s.obstacle_points[0] = {150, 120};
  s.obstacle_points[1] = {160, 125};
  rig.seeds.publish(s);
  for (int i = 0; i < 5; ++i) rig.frame();
  ge::test::expect_no_allocations(
      [&] {
        for (int i = 0; i < ge::test::steady_state_frames(1000); ++i) rig.frame();
      },
      "capture + preprocess + segment over 1000 frames");
}

TEST(SegmentStage, ACloseObstacleTurnsTheSafeRegionOff) {
  SegRig rig;
  SeedState s;
  s.obstacle_close = true;  // and no other seed: nothing is known to be floor
  rig.seeds.publish(s);
  FrameRecord rec(rig.geometry);
  rig.frame(&rec);
  EXPECT_FALSE(rec.floor_valid);
  EXPECT_EQ(rig.segment.frames_without_model(), 1u);
}

SeedLaneConfig two_front_sonars() {
  SeedLaneConfig c;
  vision::CameraGeometry g;
  g.fx = g.fy = 250;
  g.cx = 160;
  g.cy = 120;
  g.height_mm = 300;
  g.pitch_rad = 20.0 * M_PI / 180.0;
  c.camera = g;
  c.rangers = {{100, 80, 0.1, 4500}, {100, -80, -0.1, 4500}, {0, 150, 1.57, 4500}};
  return c;
}

TEST(SeedLane, TwoEchoesGiveABaseLineThroughTheirFloorPoints) {
  const SeedLane lane(two_front_sonars());
  const hal::RangeReading r[] = {
      {1500, hal::RangeStatus::kValid, 0},
      {1500, hal::RangeStatus::kValid, 0},
      {300, hal::RangeStatus::kValid, 0}};  // side sonar: ignored for the line
  const SeedState s = lane.compute(r, nullptr, {}, 7);
  ASSERT_TRUE(s.has_base_line);
  // Both points 1.5 m ahead and symmetric: the line is level, left point on the left.
  EXPECT_NEAR(s.base_line.a.y_q4, s.base_line.b.y_q4, 2);
  EXPECT_LT(s.base_line.a.x_q4, 160 * 16);
  EXPECT_GT(s.base_line.b.x_q4, 160 * 16);
  EXPECT_TRUE(s.obstacle_close);  // the side sonar's 300 mm is inside the safe distance
  EXPECT_EQ(s.stamp_ns, 7);
}

TEST(SeedLane, NoEchoPutsTheBasePointAtMaximumRange) {
  const SeedLane lane(two_front_sonars());
  const hal::RangeReading near[] = {{1000, hal::RangeStatus::kValid, 0},
                                    {1000, hal::RangeStatus::kValid, 0},
                                    {4000, hal::RangeStatus::kValid, 0}};
  const hal::RangeReading none[] = {{0, hal::RangeStatus::kNoEcho, 0},
                                    {0, hal::RangeStatus::kNoEcho, 0},
                                    {4000, hal::RangeStatus::kValid, 0}};
  const SeedState a = lane.compute(near, nullptr, {}, 0);
  const SeedState b = lane.compute(none, nullptr, {}, 0);
  ASSERT_TRUE(a.has_base_line && b.has_base_line);
  EXPECT_LT(b.base_line.a.y_q4, a.base_line.a.y_q4);  // farther: higher in the image
  EXPECT_FALSE(b.obstacle_close);
}

TEST(SeedLane, ImuPitchMovesTheBaseLine) {
  const SeedLane lane(two_front_sonars());
  const hal::RangeReading r[] = {{1500, hal::RangeStatus::kValid, 0},
                                 {1500, hal::RangeStatus::kValid, 0},
                                 {4000, hal::RangeStatus::kValid, 0}};
  hal::ImuSample nose_down;
  nose_down.attitude_valid = true;
  nose_down.pitch_mrad = 50;
  const SeedState level = lane.compute(r, nullptr, {}, 0);
  const SeedState pitched = lane.compute(r, &nose_down, {}, 0);
  EXPECT_LT(pitched.base_line.a.y_q4, level.base_line.a.y_q4);  // looking further down
}

TEST(SeedLane, FaultyRangerGivesNoBaseLine) {
  const SeedLane lane(two_front_sonars());
  const hal::RangeReading r[] = {{1500, hal::RangeStatus::kFault, 0},
                                 {1500, hal::RangeStatus::kValid, 0},
                                 {4000, hal::RangeStatus::kValid, 0}};
  EXPECT_FALSE(lane.compute(r, nullptr, {}, 0).has_base_line);
}

}  // namespace
}  // namespace ge::pipeline

namespace ge::pipeline {
namespace {

TEST(SeedLane, TwoEchoesGiveOneBandPerConeAroundTheCentre) {
  const SeedLane lane(two_front_sonars());
  const hal::RangeReading r[] = {{1500, hal::RangeStatus::kValid, 0},
                                 {1500, hal::RangeStatus::kValid, 0},
                                 {4000, hal::RangeStatus::kValid, 0}};
  const SeedState s = lane.compute(r, nullptr, {}, 0);
  ASSERT_EQ(s.echo_band_count, 2u);
  const vision::ObstacleBand& a = s.echo_bands[0];
  const vision::ObstacleBand& b = s.echo_bands[1];
  EXPECT_LT(std::min(a.x0_q4, b.x0_q4), 160 * 16);
  EXPECT_GT(std::max(a.x1_q4, b.x1_q4), 160 * 16);
  EXPECT_LT(a.x0_q4, a.x1_q4);
  EXPECT_LT(b.x0_q4, b.x1_q4);
  EXPECT_NE(a.x0_q4, b.x0_q4) << "each cone has its own columns";
  EXPECT_EQ(a.line.a.y_q4, s.base_line.a.y_q4) << "both above the base line";
  EXPECT_EQ(b.line.b.y_q4, s.base_line.b.y_q4);
}

TEST(SeedLane, NoEchoGivesNoObstacleBand) {
  const SeedLane lane(two_front_sonars());
  const hal::RangeReading r[] = {{0, hal::RangeStatus::kNoEcho, 0},
                                 {1500, hal::RangeStatus::kValid, 0},
                                 {4000, hal::RangeStatus::kValid, 0}};
  const SeedState s = lane.compute(r, nullptr, {}, 0);
  EXPECT_TRUE(s.has_base_line);
  EXPECT_EQ(s.echo_band_count, 0u);
}

// The float reference of the horizon: the image of a floor point 10^9 mm ahead.
double far_floor_row(const vision::CameraGeometry& g, double side_mm) {
  const auto p = vision::project_floor_point(g, g.x_mm + 1e9, g.y_mm + side_mm);
  return p ? p->y : -1e9;
}

TEST(SeedLane, TheHorizonBandLiesWithinAPixelBelowTheHorizon) {
  const SeedLaneConfig c = two_front_sonars();
  const SeedLane lane(c);
  const hal::RangeReading r[] = {{1500, hal::RangeStatus::kValid, 0},
                                 {1500, hal::RangeStatus::kValid, 0},
                                 {4000, hal::RangeStatus::kValid, 0}};
  const SeedState s = lane.compute(r, nullptr, {}, 0);
  ASSERT_EQ(s.band_count, 1u);
  const vision::ObstacleBand& b = s.bands[0];
  // Every column, the line level (no roll), from 0 to 1 px below the horizon (row
  // cy - fy tan(pitch) = 29.0 here; the floor 100 m ahead is 0.84 px lower).
  EXPECT_LE(b.x0_q4, 0);
  EXPECT_GE(b.x1_q4, 320 * 16);
  const double horizon = far_floor_row(*c.camera, 0);
  EXPECT_NEAR(horizon, 120 - 250 * std::tan(20.0 * M_PI / 180.0), 1e-3);
  for (const vision::ImagePointQ4& p : {b.line.a, b.line.b}) {
    EXPECT_GE(p.y_q4 / 16.0, horizon);
    EXPECT_LE(p.y_q4 / 16.0, horizon + 1.0);
  }
  EXPECT_LT(b.line.a.x_q4, b.line.b.x_q4);
}

TEST(SeedLane, TheHorizonBandFollowsTheImuRollAndPitch) {
  const SeedLaneConfig c = two_front_sonars();
  const SeedLane lane(c);
  hal::ImuSample imu;
  imu.attitude_valid = true;
  imu.pitch_mrad = -100;  // nose up: the horizon moves down the image
  imu.roll_mrad = 80;
  const SeedState s = lane.compute({}, &imu, {}, 0);
  ASSERT_EQ(s.band_count, 1u);
  vision::CameraGeometry g = *c.camera;
  g.pitch_rad -= 0.1;
  g.roll_rad += 0.08;
  // Both ends on the float reference's horizon line (within 1 px below it).
  for (const vision::ImagePointQ4& p : {s.bands[0].line.a, s.bands[0].line.b}) {
    const double x = p.x_q4 / 16.0, y = p.y_q4 / 16.0;
    const auto ref_a = vision::project_floor_point(g, g.x_mm + 1e9, g.y_mm + 1e8);
    const auto ref_b = vision::project_floor_point(g, g.x_mm + 1e9, g.y_mm - 1e8);
    ASSERT_TRUE(ref_a && ref_b);
    const double ref_y = ref_a->y + (x - ref_a->x) * (ref_b->y - ref_a->y) / (ref_b->x - ref_a->x);
    EXPECT_GE(y, ref_y - 0.1);
    EXPECT_LE(y, ref_y + 1.2);
  }
  const double slope = static_cast<double>(s.bands[0].line.b.y_q4 - s.bands[0].line.a.y_q4) /
                       static_cast<double>(s.bands[0].line.b.x_q4 - s.bands[0].line.a.x_q4);
  EXPECT_NEAR(std::abs(slope), std::tan(0.08), 0.01);
}

TEST(SeedLane, EachObstacleFeatureGivesABandAtTheFloorUnderItOverItsColumns) {
  const SeedLaneConfig c = two_front_sonars();
  const SeedLane lane(c);
  // The second lies behind the camera; the fourth 2000 km to the left (garbage), its foot
  // hundreds of millions of pixels off the view, past what a Q4 coordinate holds: neither
  // gives a band.
  const mapping::FeaturePoint f[] = {
      {1000, 100, 150}, {-400, 0, 100}, {1500, -300, 60}, {1000, 2000000000, 80}};
  const auto far = vision::project_floor_point(*c.camera, 1000, 2000000000);
  ASSERT_TRUE(far && std::abs(far->x) > 1e8) << "the fourth projects far off the view";
  const SeedState s = lane.compute({}, nullptr, {}, 0, f);
  ASSERT_EQ(s.feature_band_count, 2u) << "the one behind the camera gives none";
  const int w = c.feature_band_half_width_px;
  for (std::size_t k = 0; k < 2; ++k) {
    const mapping::FeaturePoint& p = f[k == 0 ? 0 : 2];
    const auto foot = vision::project_floor_point(*c.camera, p.x_mm, p.y_mm);
    ASSERT_TRUE(foot);
    const vision::ObstacleBand& b = s.feature_bands[k];
    EXPECT_NEAR(b.line.a.y_q4 / 16.0, foot->y, 1.0 / 16) << "level, at the foot's row";
    EXPECT_EQ(b.line.a.y_q4, b.line.b.y_q4);
    EXPECT_NEAR(b.x0_q4 / 16.0, foot->x - w, 1.0 / 16);
    EXPECT_NEAR(b.x1_q4 / 16.0, foot->x + w, 1.0 / 16);
  }
  // At most kMaxObstaclePoints features are used (100 at one spot: no joins of zero width);
  // none without a camera model.
  const std::vector<mapping::FeaturePoint> many(100, mapping::FeaturePoint{1000, 0, 100});
  EXPECT_EQ(lane.compute({}, nullptr, {}, 0, many).feature_band_count,
            SeedState::kMaxObstaclePoints);
  SeedLaneConfig blind = two_front_sonars();
  blind.camera.reset();
  EXPECT_EQ(SeedLane(blind).compute({}, nullptr, {}, 0, f).feature_band_count, 0u);
}

TEST(SeedLane, EachObstacleFeatureInTheViewGivesItsPixel) {
  // The segmentation's negative sample (vision::SeedInputs::obstacle_points): the feature's
  // own pixel, rounded, above the floor under it. Behind the camera or far off the view
  // (the fourth: 2000 km to the left): none.
  const SeedLaneConfig c = two_front_sonars();
  const SeedLane lane(c);
  const mapping::FeaturePoint f[] = {
      {1000, 100, 150}, {-400, 0, 100}, {1500, -300, 60}, {1000, 2000000000, 80}};
  const SeedState s = lane.compute({}, nullptr, {}, 0, f);
  ASSERT_EQ(s.obstacle_point_count, 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const mapping::FeaturePoint& p = f[k == 0 ? 0 : 2];
    const auto at = vision::project_point(*c.camera, p.x_mm, p.y_mm, p.z_mm);
    const auto foot = vision::project_floor_point(*c.camera, p.x_mm, p.y_mm);
    ASSERT_TRUE(at && foot);
    EXPECT_EQ(s.obstacle_points[k].x, std::lround(at->x));
    EXPECT_EQ(s.obstacle_points[k].y, std::lround(at->y));
    EXPECT_LT(at->y, foot->y - 5) << "above the floor under it";
  }
  const std::vector<mapping::FeaturePoint> many(100, mapping::FeaturePoint{1000, 0, 100});
  EXPECT_EQ(lane.compute({}, nullptr, {}, 0, many).obstacle_point_count,
            SeedState::kMaxObstaclePoints);
}

TEST(SeedLane, FeaturesWhoseFeetAreCloseAreJoinedAlongTheLineThroughTheirFeet) {
  // A face 1 m ahead with features 150 mm apart along it (feet 150 mm apart: joined), one
  // 400 mm beyond the last (not joined), and one 1 m farther back between them in the image
  // (its neighbours in column order are 1 m away: no join with it, and the face's two
  // features on either side of it in the image are not neighbours any more).
  const SeedLaneConfig c = two_front_sonars();
  ASSERT_EQ(c.feature_join_mm, 200);
  const SeedLane lane(c);
  const mapping::FeaturePoint f[] = {{1000, 150, 100}, {1000, 0, 120}, {1000, -400, 80}};
  const SeedState s = lane.compute({}, nullptr, {}, 0, f);
  ASSERT_EQ(s.feature_band_count, 4u) << "three features and one join";
  const vision::ObstacleBand& j = s.feature_bands[3];
  const auto a = vision::project_floor_point(*c.camera, 1000, 150);  // left: smaller column
  const auto b = vision::project_floor_point(*c.camera, 1000, 0);
  ASSERT_TRUE(a && b);
  ASSERT_LT(a->x, b->x);
  EXPECT_NEAR(j.line.a.x_q4 / 16.0, a->x, 1.0 / 16);
  EXPECT_NEAR(j.line.a.y_q4 / 16.0, a->y, 1.0 / 16);
  EXPECT_NEAR(j.line.b.x_q4 / 16.0, b->x, 1.0 / 16);
  EXPECT_NEAR(j.line.b.y_q4 / 16.0, b->y, 1.0 / 16);
  EXPECT_NEAR(j.x0_q4 / 16.0, a->x, 1.0 / 16);
  EXPECT_NEAR(j.x1_q4 / 16.0, b->x, 1.0 / 16);
  // A feature far behind, between the two in the image: neither join is made.
  const mapping::FeaturePoint g[] = {{1000, 150, 100}, {1000, 0, 120}, {2000, 150, 90}};
  const auto back = vision::project_floor_point(*c.camera, 2000, 150);
  ASSERT_TRUE(back && back->x > a->x && back->x < b->x);
  EXPECT_EQ(lane.compute({}, nullptr, {}, 0, g).feature_band_count, 3u);
  // Joins off: the features' own bands only; two at one spot: no join of zero width.
  SeedLaneConfig off = two_front_sonars();
  off.feature_join_mm = 0;
  EXPECT_EQ(SeedLane(off).compute({}, nullptr, {}, 0, f).feature_band_count, 3u);
  const mapping::FeaturePoint same[] = {{1000, 0, 100}, {1000, 0, 150}};
  EXPECT_EQ(lane.compute({}, nullptr, {}, 0, same).feature_band_count, 2u);
}

TEST(SeedLane, ComputingWithObstacleFeaturesMakesNoAllocation) {
  // Their pixels, bands and joins (a sort of the feet in a fixed-size array).
  const SeedLaneConfig c = two_front_sonars();
  const SeedLane lane(c);
  std::vector<mapping::FeaturePoint> f;
  for (int k = 0; k < 64; ++k) f.push_back({900 + 40 * (k % 7), -600 + 19 * k, 50 + 3 * k});
  const SeedState first = lane.compute({}, nullptr, {}, 0, f);
  ASSERT_GT(first.feature_band_count, first.obstacle_point_count) << "some joins";
  ge::test::expect_no_allocations(
      [&] {
        for (int i = 0; i < 200; ++i) {
          const SeedState s = lane.compute({}, nullptr, {}, i, f);
          ASSERT_EQ(s.feature_band_count, first.feature_band_count);
        }
      },
      "SeedLane::compute with 64 obstacle features, 200 times");
}

TEST(SeedLane, WithoutACameraModelThereIsNoHorizonBand) {
  SeedLaneConfig c = two_front_sonars();
  c.camera.reset();
  const SeedLane lane(c);
  EXPECT_EQ(lane.compute({}, nullptr, {}, 0).band_count, 0u);
}

}  // namespace
}  // namespace ge::pipeline
