// Obstacle feature points (OccupancyGrid::integrate_features): the motion lane's features
// that fail the ground test, triangulated into the robot frame. Each is a full sonar hit on
// its cell with the echo mark and its height as the top a beam must pass over, so the
// camera alone frees such a cell only after camera_misses_to_overrule_echo misses and a cone
// passing over it leaves it alone; a point below the floor (a ditch) marks its cell with a
// top no beam meets; points on the floor, off the window or with a garbage pose say nothing.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "host/mapping/camera_cells.hpp"
#include "host/mapping/occupancy_grid.hpp"
#include "mapping_test_support.hpp"

namespace ge::mapping {
namespace {

// Every cell of the window whose value differs from unknown, as (x, y) of its centre.
std::vector<std::pair<double, double>> known_cells(const OccupancyGrid& grid) {
  std::vector<std::pair<double, double>> out;
  const GridInfo info = grid.info();
  for (int r = 0; r < info.height; ++r)
    for (int col = 0; col < info.width; ++col) {
      const double x = info.origin_x_mm + (col + 0.5) * info.cell_mm;
      const double y = info.origin_y_mm + (r + 0.5) * info.cell_mm;
      if (grid.log_odds_q8_at(x, y) != OccupancyGrid::kUnknown) out.emplace_back(x, y);
    }
  return out;
}

TEST(FeaturePoints, APointIsAFullSonarHitOnTheCellItLiesOverInTheWorld) {
  OccupancyGrid grid(test::big_grid());
  // The robot at (1000, 500) facing +y: robot-frame (300, -100) is world (1100, 800).
  const Pose2D robot{1000, 500, std::numbers::pi / 2};
  grid.recentre(robot);
  const FeaturePoint p{300, -100, 80};
  grid.integrate_features({&p, 1}, robot);
  EXPECT_EQ(grid.log_odds_q8_at(1125, 825), grid.sonar_hit_q8());
  ASSERT_EQ(known_cells(grid).size(), 1u) << "that cell alone";
  EXPECT_NEAR(known_cells(grid)[0].first, 1125, 1e-9);
  EXPECT_NEAR(known_cells(grid)[0].second, 825, 1e-9);
  // Two points over one cell add up; three frames of one point make it occupied.
  const FeaturePoint two[2] = {{310, -110, 60}, {340, -140, 200}};
  grid.integrate_features(two, robot);
  EXPECT_EQ(grid.log_odds_q8_at(1125, 825), 3 * grid.sonar_hit_q8());
  EXPECT_TRUE(grid.occupied_at(1125, 825));
}

TEST(FeaturePoints, PointsOnTheFloorOffTheWindowOrWithABadPoseSayNothing) {
  OccupancyGrid grid(test::big_grid());
  const Pose2D robot{0, 0, 0};
  const FeaturePoint none[] = {{500, 0, 0}, {100000, 0, 50}, {0, -100000, 50}};
  grid.integrate_features(none, robot);
  EXPECT_TRUE(known_cells(grid).empty());
  const FeaturePoint p{500, 0, 50};
  grid.integrate_features({&p, 1}, Pose2D{std::numeric_limits<double>::quiet_NaN(), 0, 0});
  grid.integrate_features({&p, 1}, Pose2D{0, 0, std::numeric_limits<double>::infinity()});
  EXPECT_TRUE(known_cells(grid).empty());
}

TEST(FeaturePoints, APointInADitchMarksItsCellAndNoConeClearsIt) {
  // 60 mm below the floor: the ditch is an obstacle the rangers' beams pass over.
  OccupancyGrid grid(test::big_grid());
  const Pose2D robot{0, 0, 0};
  const FeaturePoint p{1025, 25, -60};
  for (int i = 0; i < 3; ++i) grid.integrate_features({&p, 1}, robot);
  ASSERT_TRUE(grid.occupied_at(1025, 25));
  const RangerGeometry g{0, 0, 0, 15 * std::numbers::pi / 180, 20, 4500, 300};
  const hal::RangeReading none{0, hal::RangeStatus::kNoEcho, 0};
  const std::int16_t before = grid.log_odds_q8_at(1025, 25);
  grid.integrate_sonar({&none, 1}, {&g, 1}, Pose2D{-1000, 25, 0}, nullptr);
  EXPECT_EQ(grid.log_odds_q8_at(1025, 25), before) << "a beam 2 m back reaches 37 mm up only";
}

TEST(FeaturePoints, TheCameraAloneFreesAFeatureCellOnlyAfterItsMisses) {
  // A floor-coloured face reads as floor; its features keep the cell occupied.
  GridConfig c = test::big_grid();
  c.camera_misses_to_overrule_echo = 10;
  OccupancyGrid grid(c);
  const Pose2D robot{0, 0, 0};
  const FeaturePoint p{1025, 25, 100};
  for (int i = 0; i < 3; ++i) grid.integrate_features({&p, 1}, robot);
  ASSERT_TRUE(grid.occupied_at(1025, 25));
  const CameraObservation floor = test::floor_at_cell(1025, 25);
  for (int i = 0; i < 9; ++i) {
    grid.integrate_camera(floor, robot);
    EXPECT_TRUE(grid.occupied_at(1025, 25)) << "miss " << i + 1;
  }
  grid.integrate_camera(floor, robot);  // the 10th: the camera decides
  EXPECT_FALSE(grid.occupied_at(1025, 25));
  // A new feature restarts the count.
  OccupancyGrid again(c);
  for (int i = 0; i < 3; ++i) again.integrate_features({&p, 1}, robot);
  for (int i = 0; i < 9; ++i) again.integrate_camera(floor, robot);
  again.integrate_features({&p, 1}, robot);
  for (int i = 0; i < 9; ++i) again.integrate_camera(floor, robot);
  EXPECT_TRUE(again.occupied_at(1025, 25));
}

TEST(FeaturePoints, AConeThatPassesOverTheFeatureLeavesItOneLowEnoughCounts) {
  // A feature 100 mm up at (2025, 25); a 15 degree sonar at 300 mm. From 1 m before it the
  // beam's lowest point there is 300 - 1000 tan 7.5 = 168 mm: over the feature, left alone.
  // From 2 m before it, 37 mm: it would have met the feature, so its free space counts.
  const RangerGeometry g{0, 0, 0, 15 * std::numbers::pi / 180, 20, 4500, 300};
  const FeaturePoint p{2025, 25, 100};
  const hal::RangeReading none{0, hal::RangeStatus::kNoEcho, 0};
  for (const double back : {1000.0, 2000.0}) {
    OccupancyGrid grid(test::big_grid());
    const Pose2D origin{0, 0, 0};
    for (int i = 0; i < 4; ++i) grid.integrate_features({&p, 1}, origin);
    const std::int16_t before = grid.log_odds_q8_at(2025, 25);
    const Pose2D robot{2025 - back, 25, 0};
    grid.integrate_sonar({&none, 1}, {&g, 1}, robot, nullptr);
    if (back < 1500) {
      EXPECT_EQ(grid.log_odds_q8_at(2025, 25), before);
    } else {
      EXPECT_EQ(grid.log_odds_q8_at(2025, 25), before + grid.sonar_miss_q8());
    }
  }
}

}  // namespace
}  // namespace ge::mapping
