// Low obstacles (OccupancyGrid::integrate_sonar, RangerGeometry::z_mm): a ranger's free cone
// does not clear a cell an echo marked where the beam's lowest point there lies above the
// top the echo proved (it can pass over what echoed), a beam low enough there does; the
// camera alone does not free an occupied echo-marked cell before
// camera_misses_to_overrule_echo misses; the footprint clearing does. A double reference of
// the geometry over random poses.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "host/mapping/camera_cells.hpp"
#include "host/mapping/occupancy_grid.hpp"
#include "mapping_test_support.hpp"

namespace ge::mapping {
namespace {

constexpr double kBeam = 15 * std::numbers::pi / 180;  // the demo robot's sonars
constexpr double kZ = 300;                             // at the camera's height, as the sim's

RangerGeometry ranger_at(double z_mm) {
  RangerGeometry g{0, 0, 0, kBeam, 20, 4500};
  g.z_mm = z_mm;
  return g;
}

void read(OccupancyGrid& grid, const RangerGeometry& g, const hal::RangeReading& z,
          const Pose2D& robot) {
  grid.integrate_sonar({&z, 1}, {&g, 1}, robot, nullptr);
}

// The cell at (2025, 25): a low box 2 m ahead of the sensor echoes (the beam's lowest point
// there is 300 - 2000 tan 7.5 deg = 37 mm, so a 150 mm box reaches into it).
constexpr double kCellX = 2025, kCellY = 25;

void echo_from_afar(OccupancyGrid& grid, const RangerGeometry& g) {
  const Pose2D robot{0, kCellY, 0};
  grid.recentre(robot);
  for (int i = 0; i < 8; ++i) read(grid, g, {2025, hal::RangeStatus::kValid, 0}, robot);
  ASSERT_EQ(grid.log_odds_q8_at(kCellX, kCellY), grid.max_log_odds_q8());
}

TEST(LowObstacle, ACloserConeThatPassesOverTheEchoDoesNotClearIt) {
  // 1 m closer the beam's lowest point over the cell is 300 - 1000 tan 7.5 = 168 mm: a
  // 150 mm box is under the beam, which now reads no echo at all.
  OccupancyGrid grid(test::big_grid());
  const RangerGeometry g = ranger_at(kZ);
  echo_from_afar(grid, g);
  const Pose2D closer{1000, kCellY, 0};
  for (int i = 0; i < 20; ++i) read(grid, g, {0, hal::RangeStatus::kNoEcho, 0}, closer);
  EXPECT_EQ(grid.log_odds_q8_at(kCellX, kCellY), grid.max_log_odds_q8());
  EXPECT_TRUE(grid.occupied_at(kCellX, kCellY));
  // The cells before the old echo had no echo on them: cleared as before.
  EXPECT_LT(grid.log_odds_q8_at(1525, kCellY), 0);
  // The rule before (height not known): the same cones clear the box away.
  OccupancyGrid before(test::big_grid());
  const RangerGeometry unknown = ranger_at(0);
  echo_from_afar(before, unknown);
  for (int i = 0; i < 20; ++i) read(before, unknown, {0, hal::RangeStatus::kNoEcho, 0}, closer);
  EXPECT_FALSE(before.occupied_at(kCellX, kCellY));
}

TEST(LowObstacle, ABeamLowEnoughThereClearsTheCell) {
  // An echo at 1 m proves a top of at least 300 - 1000 tan 7.5 = 168 mm. From 2 m back the
  // beam's lowest point over the cell is 37 mm: it would have met such an obstacle, so its
  // free space counts (and takes the mark away).
  OccupancyGrid grid(test::big_grid());
  const RangerGeometry g = ranger_at(kZ);
  const Pose2D near{1025, kCellY, 0};
  grid.recentre(near);
  for (int i = 0; i < 8; ++i) read(grid, g, {1000, hal::RangeStatus::kValid, 0}, near);
  ASSERT_TRUE(grid.occupied_at(kCellX, kCellY));
  const Pose2D back{25, kCellY, 0};
  read(grid, g, {0, hal::RangeStatus::kNoEcho, 0}, back);
  EXPECT_EQ(grid.log_odds_q8_at(kCellX, kCellY), grid.max_log_odds_q8() + grid.sonar_miss_q8());
  for (int i = 0; i < 20; ++i) read(grid, g, {0, hal::RangeStatus::kNoEcho, 0}, back);
  EXPECT_FALSE(grid.occupied_at(kCellX, kCellY));
  // ... but from 1.5 m back (lowest point 103 mm, under the proven 168) too: the same rule.
  OccupancyGrid mid(test::big_grid());
  mid.recentre(near);
  for (int i = 0; i < 8; ++i) read(mid, g, {1000, hal::RangeStatus::kValid, 0}, near);
  read(mid, g, {0, hal::RangeStatus::kNoEcho, 0}, Pose2D{525, kCellY, 0});
  EXPECT_LT(mid.log_odds_q8_at(kCellX, kCellY), mid.max_log_odds_q8());
  // From 0.5 m back (lowest point 234 mm, above it) the cone passes over: kept.
  OccupancyGrid closer(test::big_grid());
  closer.recentre(near);
  for (int i = 0; i < 8; ++i) read(closer, g, {1000, hal::RangeStatus::kValid, 0}, near);
  read(closer, g, {0, hal::RangeStatus::kNoEcho, 0}, Pose2D{1525, kCellY, 0});
  EXPECT_EQ(closer.log_odds_q8_at(kCellX, kCellY), closer.max_log_odds_q8());
}

TEST(LowObstacle, BesideTheAxisTheBeamIsThinnerAndPassesOverMore) {
  // An echo at 1360 mm proves a top of 300 - 1360 tan 7.5 = 121 mm (stored 120). From 1.5 m
  // the beam's lowest point is 103 mm on the axis, cleared; 100 mm beside it the beam spans
  // 300 -+ sqrt(197^2 - 100^2) = 300 -+ 170 mm, lowest 130 mm, above 120: kept.
  const RangerGeometry g = ranger_at(kZ);
  const double side_y = kCellY + 100;
  for (const bool beside : {false, true}) {
    OccupancyGrid grid(test::big_grid());
    const double y = beside ? side_y : kCellY;
    const Pose2D echo_pose{kCellX - 1360, kCellY, 0};
    grid.recentre(echo_pose);
    for (int i = 0; i < 8; ++i) read(grid, g, {1360, hal::RangeStatus::kValid, 0}, echo_pose);
    ASSERT_TRUE(grid.occupied_at(kCellX, y)) << beside;
    read(grid, g, {0, hal::RangeStatus::kNoEcho, 0}, Pose2D{kCellX - 1500, kCellY, 0});
    if (beside) {
      EXPECT_EQ(grid.log_odds_q8_at(kCellX, y), grid.max_log_odds_q8());
    } else {
      EXPECT_LT(grid.log_odds_q8_at(kCellX, y), grid.max_log_odds_q8());
    }
  }
}

// The double reference: every marked cell in the cone of the second reading is left alone
// exactly when the beam's lowest point over it is above the top the first echo proved (cells
// within 6 mm of the boundary are skipped: the top is stored in 4 mm steps, rounded down,
// and the cone's width in Q16).
TEST(LowObstacle, TheRuleMatchesADoubleReferenceOverRandomPoses) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  int kept = 0, cleared = 0;
  for (int trial = 0; trial < 60; ++trial) {
    OccupancyGrid grid(test::big_grid());
    RangerGeometry g = ranger_at(150 + 300 * uni(rng));
    g.beam_width_rad = (10 + 20 * uni(rng)) * std::numbers::pi / 180;
    const double tan_a = std::tan(g.beam_width_rad / 2);
    const Pose2D first{0, 0, (uni(rng) - 0.5) * 0.6};
    grid.recentre(first);
    const auto range = static_cast<std::uint32_t>(800 + 1600 * uni(rng));
    for (int i = 0; i < 8; ++i) read(grid, g, {range, hal::RangeStatus::kValid, 0}, first);
    const double top = std::max(0.0, g.z_mm - range * tan_a);
    const Pose2D second{-1200 + 1800 * uni(rng), (uni(rng) - 0.5) * 300, (uni(rng) - 0.5) * 0.4};
    std::vector<std::pair<double, double>> marked;
    for (double y = -1500; y < 1500; y += 50) {
      for (double x = 0; x < 3000; x += 50) {
        if (grid.log_odds_q8_at(x + 25, y + 25) == grid.max_log_odds_q8())
          marked.emplace_back(x + 25, y + 25);
      }
    }
    ASSERT_FALSE(marked.empty());
    read(grid, g, {0, hal::RangeStatus::kNoEcho, 0}, second);
    const double c = std::cos(second.yaw_rad), s = std::sin(second.yaw_rad);
    for (const auto& [x, y] : marked) {
      const double dx = x - second.x_mm, dy = y - second.y_mm;
      const double along = dx * c + dy * s, across = -dx * s + dy * c;
      if (along <= 0 || std::fabs(across) > along * tan_a * 0.98) continue;  // not in the cone
      if (along * along + across * across > 4490.0 * 4490.0) continue;
      const double half = std::sqrt(std::max(0.0, std::pow(along * tan_a, 2) - across * across));
      const double lowest = g.z_mm - half;
      if (std::fabs(lowest - top) < 6) continue;
      const bool is_kept = grid.log_odds_q8_at(x, y) == grid.max_log_odds_q8();
      EXPECT_EQ(is_kept, lowest > top) << "trial " << trial << " cell " << x << "," << y
                                       << " lowest " << lowest << " top " << top;
      ++(is_kept ? kept : cleared);
    }
  }
  EXPECT_GT(kept, 20);
  EXPECT_GT(cleared, 20);
}

TEST(LowObstacle, TheCameraAloneFreesAnEchoedCellOnlyAfterItsMisses) {
  // A floor-coloured box reads as floor: its camera misses hold the occupied echo cell at the
  // threshold for camera_misses_to_overrule_echo - 1 frames; the next takes the mark away and
  // the misses count in full from then on.
  GridConfig c = test::big_grid();
  c.camera_misses_to_overrule_echo = 10;
  OccupancyGrid grid(c);
  const RangerGeometry g = ranger_at(kZ);
  echo_from_afar(grid, g);
  const CameraObservation floor = test::floor_at_cell(kCellX, 0);
  const Pose2D robot{0, kCellY, 0};
  for (int i = 0; i < 9; ++i) {
    grid.integrate_camera(floor, robot);
    EXPECT_TRUE(grid.occupied_at(kCellX, kCellY)) << "miss " << i + 1;
  }
  EXPECT_EQ(grid.log_odds_q8_at(kCellX, kCellY), grid.occupied_threshold_q8());
  grid.integrate_camera(floor, robot);  // the 10th: the camera decides
  EXPECT_EQ(grid.log_odds_q8_at(kCellX, kCellY),
            grid.occupied_threshold_q8() + grid.camera_miss_q8());
  EXPECT_FALSE(grid.occupied_at(kCellX, kCellY));
  // And the mark is gone: a cone passing over now clears the cell too.
  const std::int16_t now = grid.log_odds_q8_at(kCellX, kCellY);
  read(grid, g, {0, hal::RangeStatus::kNoEcho, 0}, Pose2D{1000, kCellY, 0});
  EXPECT_EQ(grid.log_odds_q8_at(kCellX, kCellY), now + grid.sonar_miss_q8());
  // A new echo restarts the count.
  OccupancyGrid again(c);
  echo_from_afar(again, g);
  for (int i = 0; i < 9; ++i) again.integrate_camera(floor, robot);
  read(again, g, {2025, hal::RangeStatus::kValid, 0}, robot);
  for (int i = 0; i < 9; ++i) again.integrate_camera(floor, robot);
  EXPECT_TRUE(again.occupied_at(kCellX, kCellY));
  // 0: the rule before, the camera's misses count in full at once.
  c.camera_misses_to_overrule_echo = 0;
  OccupancyGrid off(c);
  echo_from_afar(off, g);
  for (int i = 0; i < 6; ++i) off.integrate_camera(floor, robot);
  EXPECT_FALSE(off.occupied_at(kCellX, kCellY));
}

TEST(LowObstacle, TheFootprintClearingTakesTheMarkAway) {
  OccupancyGrid grid(test::big_grid());
  const RangerGeometry g = ranger_at(kZ);
  echo_from_afar(grid, g);
  ASSERT_GT(grid.clear_footprint(Pose2D{kCellX, kCellY, 0}, 100, 100), 0U);
  EXPECT_EQ(grid.log_odds_q8_at(kCellX, kCellY), -grid.max_log_odds_q8());
  // No mark: the camera's next miss is not held, and a cone passing over lowers it further.
  grid.integrate_camera(test::floor_at_cell(kCellX, 0), Pose2D{0, kCellY, 0});
  EXPECT_EQ(grid.log_odds_q8_at(kCellX, kCellY), -grid.max_log_odds_q8());  // saturated
  const CameraObservation hit = [] {
    CameraObservation o = test::floor_at_cell(kCellX, 0);
    o.fraction_q8[2 * 5 + 2] = 256;
    return o;
  }();
  grid.integrate_camera(hit, Pose2D{0, kCellY, 0});
  EXPECT_EQ(grid.log_odds_q8_at(kCellX, kCellY),
            -grid.max_log_odds_q8() + grid.camera_only_hit_q8())
      << "no echo mark: the weak camera-only step";
}

}  // namespace
}  // namespace ge::mapping
