// The sonar inverse sensor model over a ranger's cone: free before the echo, occupied on the
// arc at it, nothing beyond or outside the cone; no echo clears to max range; evidence is
// weighted below the camera where the camera judged the cell.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "host/mapping/camera_cells.hpp"
#include "host/mapping/occupancy_grid.hpp"
#include "mapping_test_support.hpp"

namespace ge::mapping {
namespace {

const RangerGeometry kFront{180, 0, 0, 15 * std::numbers::pi / 180, 20, 4500};

void update(OccupancyGrid& grid, const hal::RangeReading& z, const Pose2D& robot,
            const CameraObservation* seen = nullptr) {
  grid.integrate_sonar({&z, 1}, {&kFront, 1}, robot, seen);
}

TEST(SonarModel, AnEchoClearsTheConeBeforeItAndMarksTheArcAtIt) {
  OccupancyGrid grid(GridConfig{});
  const Pose2D robot{0, 0, 0};
  grid.recentre(robot);
  update(grid, {1000, hal::RangeStatus::kValid, 0}, robot);
  // Sensor at x = 180: the echo arc is at x = 1180 on the axis.
  EXPECT_EQ(grid.log_odds_q8_at(1180, 0), grid.sonar_hit_q8());
  EXPECT_EQ(grid.log_odds_q8_at(1180, 100), grid.sonar_hit_q8()) << "the arc spans the cone";
  EXPECT_EQ(grid.log_odds_q8_at(700, 0), grid.sonar_miss_q8());
  EXPECT_EQ(grid.log_odds_q8_at(1400, 0), OccupancyGrid::kUnknown) << "beyond the echo";
  EXPECT_EQ(grid.log_odds_q8_at(700, 300), OccupancyGrid::kUnknown) << "outside the cone";
  EXPECT_EQ(grid.log_odds_q8_at(0, 0), OccupancyGrid::kUnknown) << "behind the sensor";
}

TEST(SonarModel, RepeatedEchoesMakeTheArcOccupiedForThePlanner) {
  OccupancyGrid grid(GridConfig{});
  const Pose2D robot{0, 0, 0};
  grid.recentre(robot);
  for (int i = 0; i < 4; ++i) update(grid, {1000, hal::RangeStatus::kValid, 0}, robot);
  EXPECT_TRUE(grid.occupied_at(1180, 0));
  EXPECT_FALSE(grid.occupied_at(700, 0));
}

TEST(SonarModel, NoEchoClearsTheConeToMaxRange) {
  GridConfig cfg;
  cfg.size_cells = 200;  // 10 m, so the whole 4.5 m cone is inside
  OccupancyGrid grid(cfg);
  const Pose2D robot{0, 0, 0};
  grid.recentre(robot);
  update(grid, {0, hal::RangeStatus::kNoEcho, 0}, robot);
  for (double x : {500.0, 2000.0, 4000.0, 4600.0}) {
    EXPECT_EQ(grid.log_odds_q8_at(x, 0), grid.sonar_miss_q8()) << x;
  }
  EXPECT_EQ(grid.log_odds_q8_at(4800, 0), OccupancyGrid::kUnknown) << "past max range + mount";
}

TEST(SonarModel, TooCloseFaultAndNotYetSayNothing) {
  OccupancyGrid grid(GridConfig{});
  const Pose2D robot{0, 0, 0};
  grid.recentre(robot);
  for (hal::RangeStatus s :
       {hal::RangeStatus::kTooClose, hal::RangeStatus::kFault, hal::RangeStatus::kNotYet}) {
    update(grid, {500, s, 0}, robot);
  }
  std::vector<std::int8_t> out(80 * 80);
  GridInfo info;
  grid.export_occupancy(out, info);
  for (std::int8_t v : out) EXPECT_EQ(v, -1);
}

TEST(SonarModel, TheConeTurnsWithTheRobot) {
  OccupancyGrid grid(GridConfig{});
  const Pose2D robot{100, 200, std::numbers::pi / 2};  // facing +y: the sensor is at (100, 380)
  grid.recentre(robot);
  update(grid, {1000, hal::RangeStatus::kValid, 0}, robot);
  EXPECT_EQ(grid.log_odds_q8_at(100, 1380), grid.sonar_hit_q8());
  EXPECT_EQ(grid.log_odds_q8_at(100, 900), grid.sonar_miss_q8());
  EXPECT_EQ(grid.log_odds_q8_at(1180, 200), OccupancyGrid::kUnknown);
}

TEST(SonarModel, CellsTheCameraJudgedGetAQuarterOfTheSonarEvidence) {
  const vision::CameraGeometry g = test::demo_camera();
  GridConfig cfg;
  cfg.trusted_range_mm = 900;  // the camera judges the near part of the cone only
  const CameraCellProjector projector(g, 320, 240, cfg);
  CameraObservation seen = projector.make_observation();
  const test::Mask m = test::draw_mask(g, 320, 240, [](double, double) { return false; });
  ASSERT_TRUE(projector.observe(m.view(), seen));
  OccupancyGrid grid(cfg);
  const Pose2D robot{0, 0, 0};
  grid.recentre(robot);
  update(grid, {1000, hal::RangeStatus::kValid, 0}, robot, &seen);
  ASSERT_TRUE(seen.seen_at(725, 25));
  EXPECT_EQ(grid.log_odds_q8_at(700, 0), grid.sonar_miss_q8() * 64 / 256);
  ASSERT_FALSE(seen.seen_at(1175, 25));
  EXPECT_EQ(grid.log_odds_q8_at(1180, 0), grid.sonar_hit_q8()) << "beyond the camera's cells";
}

}  // namespace
}  // namespace ge::mapping
