// The grid stage between segment and sink: it maps a frame's floor mask at the published
// pose, integrates each ranger reading and each obstacle feature publication once, publishes
// a snapshot into the grid channel, hands the frame on, and allocates nothing over 1000
// steady-state frames.

#include "host/pipeline/grid_stage.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "mapping_test_support.hpp"
#include "tests/support/alloc_guard.hpp"

namespace ge::pipeline {
namespace {

struct Fixture {
  FrameGeometry geometry{320, 240, 1};
  core::FramePool<FrameRecord> pool{4, [this](std::size_t) { return FrameRecord(geometry); }};
  core::SpscRing<core::FrameHandle> in{4}, out{4};
  core::LatestValue<PoseState> pose;
  core::LatestValue<RangeState> ranges;
  core::LatestValue<FeatureState> features;
  core::LatestValue<GridSnapshot> grid;
  GridStage stage;
  mapping::test::Mask mask;

  static GridStageConfig config() {
    GridStageConfig c;
    c.camera = mapping::test::demo_camera();
    c.rangers = {{180, 0, 0, 0.26, 20, 4500}};
    return c;
  }
  Fixture()
      : stage(geometry, config(), pool, in, out, &pose, &ranges, grid, &features),
        mask(mapping::test::draw_mask(
            mapping::test::demo_camera(), 320, 240,
            [](double x, double y) { return x >= 1500 && x < 1700 && y > -200 && y < 200; })) {}

  // One frame with the mask through the stage; the frame comes out and goes back to the pool.
  void frame(std::uint32_t sequence, bool floor_valid = true) {
    const core::FrameHandle h = pool.acquire();
    FrameRecord& r = pool[h];
    r.info.sequence = sequence;
    r.floor_valid = floor_valid;
    const vision::PlaneView m = r.floor_mask();
    std::memcpy(m.data, mask.data.data(), mask.data.size());
    ASSERT_TRUE(in.try_push(h));
    ASSERT_EQ(stage.step(), core::StepResult::kWorked);
    core::FrameHandle* o = out.front();
    ASSERT_NE(o, nullptr);
    pool.release(*o);
    out.pop();
  }
};

TEST(GridStage, PublishesTheGridBuiltAtThePublishedPoseAndHandsTheFrameOn) {
  Fixture f;
  f.pose.publish({{1000, -500, 0}, 0});
  f.frame(7);
  core::LatestValue<GridSnapshot>::Read read{};
  std::uint64_t cursor = 0;
  ASSERT_TRUE(f.grid.read(read, cursor));
  const GridSnapshot& s = read.value;
  EXPECT_EQ(s.frame_sequence, 7u);
  EXPECT_TRUE(s.camera_valid);
  EXPECT_EQ(s.pose.x_mm, 1000);
  EXPECT_EQ(s.info.width, 80);
  EXPECT_EQ(s.info.origin_x_mm, (20 - 40) * 50);
  EXPECT_EQ(s.info.origin_y_mm, (-10 - 40) * 50);
  // Obstacle 1500..1700 ahead of the robot: world x 2500..2700, y -700..-300.
  const int col = static_cast<int>((2575 - s.info.origin_x_mm) / 50);
  const int row = static_cast<int>((-475 - s.info.origin_y_mm) / 50);
  EXPECT_GT(s.cells[static_cast<std::size_t>(row * 80 + col)], 50);
  const int free_col = static_cast<int>((2000 - s.info.origin_x_mm) / 50);
  EXPECT_LT(s.cells[static_cast<std::size_t>(row * 80 + free_col)], 50);
  EXPECT_GE(s.cells[static_cast<std::size_t>(row * 80 + free_col)], 0);
  EXPECT_NEAR(s.sonar.distance_mm[s.sonar.bin_of(0.0)], 1500, 60);
}

TEST(GridStage, AFrameWithoutAFloorModelMapsNothingFromTheCamera) {
  Fixture f;
  f.frame(1, false);
  core::LatestValue<GridSnapshot>::Read read{};
  std::uint64_t cursor = 0;
  ASSERT_TRUE(f.grid.read(read, cursor));
  EXPECT_FALSE(read.value.camera_valid);
  ASSERT_EQ(read.value.info.width, 80);
  for (std::size_t i = 0; i < 80 * 80; ++i) ASSERT_EQ(read.value.cells[i], -1) << i;
  EXPECT_EQ(read.value.sonar.distance_mm[90], mapping::VisualSonarBins::kNotSeen);
}

TEST(GridStage, EachRangerReadingIsEvidenceOnceHoweverManyFramesPass) {
  Fixture f;
  RangeState r;
  r.count = 1;
  r.readings[0] = {1000, hal::RangeStatus::kValid, 0};
  f.ranges.publish(r);
  f.frame(1, false);
  const std::int16_t once = f.stage.grid().log_odds_q8_at(1180, 0);
  EXPECT_EQ(once, f.stage.grid().sonar_hit_q8());
  f.frame(2, false);
  f.frame(3, false);
  EXPECT_EQ(f.stage.grid().log_odds_q8_at(1180, 0), once);
  f.ranges.publish(r);
  f.frame(4, false);
  EXPECT_EQ(f.stage.grid().log_odds_q8_at(1180, 0), 2 * once);
}

TEST(GridStage, EachFeaturePublicationIsEvidenceOnceAtThePublishedPose) {
  Fixture f;
  f.pose.publish({{1000, 0, 1.5707963267948966}, 0});  // facing +y
  FeatureState fs;
  fs.count = 1;
  fs.points[0] = {500, 0, 120};  // 500 mm ahead: world (1000, 500)
  f.features.publish(fs);
  f.frame(1, false);
  EXPECT_EQ(f.stage.grid().log_odds_q8_at(1010, 510), f.stage.grid().sonar_hit_q8());
  f.frame(2, false);
  EXPECT_EQ(f.stage.grid().log_odds_q8_at(1010, 510), f.stage.grid().sonar_hit_q8());
  f.features.publish(fs);
  f.frame(3, false);
  EXPECT_EQ(f.stage.grid().log_odds_q8_at(1010, 510), 2 * f.stage.grid().sonar_hit_q8());
  // Published with no points: nothing.
  f.features.publish(FeatureState{});
  f.frame(4, false);
  EXPECT_EQ(f.stage.grid().log_odds_q8_at(1010, 510), 2 * f.stage.grid().sonar_hit_q8());
}

TEST(GridStage, ThousandSteadyStateFramesAllocateNothing) {
  Fixture f;
  RangeState r;
  r.count = 1;
  r.readings[0] = {1400, hal::RangeStatus::kValid, 0};
  FeatureState fs;
  fs.count = 2;
  fs.points[0] = {900, 100, 80};
  fs.points[1] = {1300, -100, 200};
  f.frame(0);
  ge::test::expect_no_allocations(
      [&] {
        for (std::uint32_t i = 1; i <= 1000; ++i) {
          f.pose.publish({{2.0 * i, 0, 0.0005 * i}, 0});
          if (i % 3 == 0) f.ranges.publish(r);
          if (i % 2 == 0) f.features.publish(fs);
          f.frame(i);
        }
      },
      "the grid stage");
}

TEST(GridStage, AGridLargerThanTheChannelCarriesIsRejectedAtStartUp) {
  FrameGeometry geometry{320, 240, 1};
  core::FramePool<FrameRecord> pool{2, [&](std::size_t) { return FrameRecord(geometry); }};
  core::SpscRing<core::FrameHandle> in{2}, out{2};
  core::LatestValue<GridSnapshot> grid;
  GridStageConfig c = Fixture::config();
  c.grid.size_cells = 200;
  EXPECT_THROW(GridStage(geometry, c, pool, in, out, nullptr, nullptr, grid),
               std::invalid_argument);
}

}  // namespace
}  // namespace ge::pipeline
