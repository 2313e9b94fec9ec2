// The world map the robot-centred grid feeds for long runs (issue 5): evidence survives the
// local grid scrolling it out, coarser world cells keep the most occupied local cell, cells
// off the map are counted, merging allocates nothing, bad configurations name their field.

#include "host/mapping/world_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "host/mapping/occupancy_grid.hpp"
#include "tests/support/alloc_guard.hpp"

namespace ge::mapping {
namespace {

// As occupancy_grid_test: a narrow cone along the robot's heading, free up to the echo and
// occupied at it, repeated until the cells are well past the occupied threshold.
void observe_echo(OccupancyGrid& grid, const Pose2D& robot, std::uint32_t range_mm,
                  hal::RangeStatus status = hal::RangeStatus::kValid) {
  const RangerGeometry ranger{0, 0, 0, 0.1, 20, 4500};
  const hal::RangeReading z{range_mm, status, 0};
  for (int i = 0; i < 10; ++i) grid.integrate_sonar({&z, 1}, {&ranger, 1}, robot, nullptr);
}

// Calls f(x_mm, y_mm, log_odds_q8) for every local cell's centre, through the public API.
template <typename F>
void for_each_local_cell(const OccupancyGrid& grid, F&& f) {
  const GridInfo li = grid.info();
  for (std::int32_t r = 0; r < li.height; ++r) {
    for (std::int32_t c = 0; c < li.width; ++c) {
      const double x = li.origin_x_mm + (c + 0.5) * li.cell_mm;
      const double y = li.origin_y_mm + (r + 0.5) * li.cell_mm;
      f(x, y, grid.log_odds_q8_at(x, y));
    }
  }
}

WorldMapConfig world_config(double x0, double y0, std::int32_t w, std::int32_t h,
                            std::int32_t cell_mm) {
  WorldMapConfig c;
  c.origin_x_mm = x0;
  c.origin_y_mm = y0;
  c.width_cells = w;
  c.height_cells = h;
  c.cell_mm = cell_mm;
  return c;
}

TEST(WorldMap, StartsUnknownAndTakesTheLocalGridsSaturationAndThreshold) {
  const OccupancyGrid local(GridConfig{});
  const WorldMap world(world_config(-1000, -500, 40, 20, 50), local);
  EXPECT_EQ(world.max_log_odds_q8(), local.max_log_odds_q8());
  EXPECT_EQ(world.occupied_threshold_q8(), local.occupied_threshold_q8());
  std::vector<std::int8_t> out(40 * 20, 7);
  GridInfo info;
  world.export_occupancy(out, info);
  EXPECT_EQ(info.width, 40);
  EXPECT_EQ(info.height, 20);
  EXPECT_EQ(info.cell_mm, 50);
  EXPECT_EQ(info.origin_x_mm, -1000);
  EXPECT_EQ(info.origin_y_mm, -500);
  for (std::int8_t v : out) EXPECT_EQ(v, -1);
  std::vector<std::int8_t> small(40 * 20 - 1);
  world.export_occupancy(small, info);
  EXPECT_EQ(info.width, 0) << "a buffer too small is refused";
}

TEST(WorldMap, KeepsObstaclesTheLocalGridScrolledOutDuringATenMetreDrive) {
  OccupancyGrid local(GridConfig{});                                // 80 x 50 mm: a 4 m window
  WorldMap world(world_config(-2000, -3000, 300, 120, 50), local);  // x -2..13 m, y -3..3 m
  Pose2D robot{0, 0, 0};
  local.recentre(robot);
  observe_echo(local, robot, 1500);  // obstacle at (1500, 0), free cells before it
  observe_echo(local, Pose2D{0, 0, std::numbers::pi / 2}, 1000);  // obstacle at (0, 1000)
  ASSERT_TRUE(local.occupied_at(1525, 25));
  ASSERT_TRUE(local.occupied_at(25, 1025));
  // What the local grid knew at the start, in the ROS layout, to compare at the end.
  const GridInfo start_info = local.info();
  std::vector<std::int8_t> start(80 * 80);
  GridInfo ignored;
  local.export_occupancy(start, ignored);
  const std::int16_t obstacle_q8 = local.log_odds_q8_at(1525, 25);
  const std::int16_t free_q8 = local.log_odds_q8_at(725, 25);
  ASSERT_LT(free_q8, 0);
  ASSERT_NE(free_q8, OccupancyGrid::kUnknown);
  world.merge(local);
  for (int step = 1; step <= 100; ++step) {  // 10 m along x in 100 mm steps
    robot.x_mm = 100.0 * step;
    local.recentre(robot);
    world.merge(local);
  }
  EXPECT_EQ(local.log_odds_q8_at(1525, 25), OccupancyGrid::kUnknown) << "scrolled out";
  EXPECT_EQ(local.log_odds_q8_at(25, 1025), OccupancyGrid::kUnknown) << "scrolled out";
  EXPECT_TRUE(world.occupied_at(1525, 25));
  EXPECT_TRUE(world.occupied_at(25, 1025));
  EXPECT_EQ(world.log_odds_q8_at(1525, 25), obstacle_q8);
  EXPECT_EQ(world.log_odds_q8_at(725, 25), free_q8) << "free stays free";
  EXPECT_FALSE(world.occupied_at(725, 25));
  EXPECT_EQ(world.log_odds_q8_at(1525, -1500), WorldMap::kUnknown) << "in view, never observed";
  EXPECT_EQ(world.log_odds_q8_at(8000, 0), WorldMap::kUnknown) << "driven over, never observed";
  EXPECT_EQ(world.log_odds_q8_at(12000, 2800), WorldMap::kUnknown) << "never in the window";
  EXPECT_EQ(world.dropped(), 0u);
  // Cell for cell, the world map is exactly what the local grid held at the start.
  std::vector<std::int8_t> out(300 * 120);
  GridInfo info;
  world.export_occupancy(out, info);
  const int dc = static_cast<int>((start_info.origin_x_mm - info.origin_x_mm) / 50);
  const int dr = static_cast<int>((start_info.origin_y_mm - info.origin_y_mm) / 50);
  int known = 0, known_start = 0;
  for (std::int8_t v : out) known += v >= 0 ? 1 : 0;
  for (int r = 0; r < 80; ++r) {
    for (int c = 0; c < 80; ++c) {
      const std::int8_t v = start[static_cast<std::size_t>(r * 80 + c)];
      known_start += v >= 0 ? 1 : 0;
      EXPECT_EQ(out[static_cast<std::size_t>((r + dr) * 300 + (c + dc))], v) << c << ", " << r;
    }
  }
  EXPECT_GT(known_start, 20);
  EXPECT_EQ(known, known_start) << "nothing else became known";
}

TEST(WorldMap, AtEqualCellSizeTheNewestLocalEvidenceReplacesTheWorldCell) {
  OccupancyGrid local(GridConfig{});
  WorldMap world(world_config(-2000, -2000, 80, 80, 50), local);
  const Pose2D robot{0, 0, 0};
  local.recentre(robot);
  observe_echo(local, robot, 1500);
  world.merge(local);
  ASSERT_TRUE(world.occupied_at(1525, 25));
  // The obstacle went away: no echo clears the cone; the world follows the local grid,
  // which has already accumulated both, instead of counting the old evidence again.
  for (int i = 0; i < 3; ++i) observe_echo(local, robot, 0, hal::RangeStatus::kNoEcho);
  ASSERT_LT(local.log_odds_q8_at(1525, 25), 0);
  world.merge(local);
  EXPECT_EQ(world.log_odds_q8_at(1525, 25), local.log_odds_q8_at(1525, 25));
  EXPECT_FALSE(world.occupied_at(1525, 25));
}

TEST(WorldMap, ACoarserWorldCellTakesTheMostOccupiedOfItsLocalCells) {
  OccupancyGrid local(GridConfig{});  // 50 mm
  // 100 mm cells, origin off the local lattice by half a local cell.
  WorldMap world(world_config(-1975, -2025, 40, 40, 100), local);
  const Pose2D robot{0, 0, 0};
  local.recentre(robot);
  observe_echo(local, Pose2D{0, 0, 0.4}, 0, hal::RangeStatus::kNoEcho);
  observe_echo(local, robot, 1500);  // the occupied cells last in x within a world cell
  observe_echo(local, Pose2D{0, 0, std::numbers::pi}, 1000);  // and first in x
  world.merge(local);
  // Reference: max log-odds over the local evidence cells whose centre is in each world cell.
  std::map<std::pair<int, int>, std::int16_t> expected;
  std::map<std::pair<int, int>, std::pair<bool, bool>> occupied_free;
  for_each_local_cell(local, [&](double x, double y, std::int16_t l) {
    if (l == OccupancyGrid::kUnknown) return;
    const std::pair<int, int> key{static_cast<int>(std::floor((x + 1975) / 100)),
                                  static_cast<int>(std::floor((y + 2025) / 100))};
    const auto [it, fresh] = expected.emplace(key, l);
    if (!fresh) it->second = std::max(it->second, l);
    auto& of = occupied_free[key];
    (l >= local.occupied_threshold_q8() ? of.first : of.second) = true;
  });
  ASSERT_FALSE(expected.empty());
  int mixed = 0;
  for (const auto& [key, l] : expected) {
    const double x = -1975 + (key.first + 0.5) * 100, y = -2025 + (key.second + 0.5) * 100;
    EXPECT_EQ(world.log_odds_q8_at(x, y), l) << x << ", " << y;
    if (occupied_free[key].first) {
      EXPECT_TRUE(world.occupied_at(x, y))
          << "an occupied local cell makes its world cell occupied";
    }
    if (occupied_free[key].first && occupied_free[key].second) ++mixed;
  }
  EXPECT_GT(mixed, 0) << "the scene has world cells holding occupied and free local cells";
  std::vector<std::int8_t> out(40 * 40);
  GridInfo info;
  world.export_occupancy(out, info);
  int known = 0;
  for (std::int8_t v : out) known += v >= 0 ? 1 : 0;
  EXPECT_EQ(known, static_cast<int>(expected.size())) << "only cells touched became known";
}

TEST(WorldMap, ACoarserWorldCellTouchedAgainIsReplacedNotMaxedWithItsOlderContent) {
  OccupancyGrid local(GridConfig{});
  WorldMap world(world_config(-2000, -2000, 20, 20, 200), local);  // 4 x 4 local cells each
  const Pose2D robot{0, 0, 0};
  local.recentre(robot);
  observe_echo(local, robot, 1500);
  world.merge(local);
  ASSERT_TRUE(world.occupied_at(1500, 0));
  for (int i = 0; i < 4; ++i) observe_echo(local, Pose2D{0, 0, 0}, 0, hal::RangeStatus::kNoEcho);
  // Wide enough that every local cell of the world cell [1400,1600) x [0,200) was cleared.
  for (double dy : {-0.06, -0.03, 0.03, 0.06}) {
    for (int i = 0; i < 4; ++i) observe_echo(local, Pose2D{0, 0, dy}, 0, hal::RangeStatus::kNoEcho);
  }
  std::int16_t best = INT16_MIN;
  for (double x = 1425; x < 1600; x += 50) {
    for (double y = 25; y < 200; y += 50) best = std::max(best, local.log_odds_q8_at(x, y));
  }
  ASSERT_LT(best, local.occupied_threshold_q8());
  world.merge(local);
  EXPECT_EQ(world.log_odds_q8_at(1500, 100), best);
  EXPECT_FALSE(world.occupied_at(1500, 100));
}

TEST(WorldMap, LocalCellsOffTheMapAreDroppedAndCounted) {
  OccupancyGrid local(GridConfig{});
  WorldMap world(world_config(0, -250, 20, 10, 50), local);  // x 0..1 m, y -0.25..0.25 m
  const Pose2D robot{0, 0, 0};
  local.recentre(robot);
  observe_echo(local, robot, 1500);
  observe_echo(local, Pose2D{0, 0, std::numbers::pi}, 800);  // behind the robot, off the map
  std::uint64_t outside = 0;
  for_each_local_cell(local, [&](double x, double y, std::int16_t l) {
    if (l != OccupancyGrid::kUnknown && (x < 0 || x >= 1000 || y < -250 || y >= 250)) ++outside;
  });
  ASSERT_GT(outside, 0u);
  world.merge(local);
  EXPECT_EQ(world.dropped(), outside);
  EXPECT_EQ(world.log_odds_q8_at(525, 25), local.log_odds_q8_at(525, 25)) << "inside: merged";
  world.merge(local);
  EXPECT_EQ(world.dropped(), 2 * outside) << "summed over merges";
}

TEST(WorldMap, AGridWithAnotherCellSizeIsNotMerged) {
  const OccupancyGrid local(GridConfig{});
  WorldMap world(world_config(-2000, -2000, 40, 40, 100), local);
  GridConfig other;
  other.cell_mm = 100;
  OccupancyGrid coarse(other);
  coarse.recentre(Pose2D{});
  observe_echo(coarse, Pose2D{}, 1500);
  world.merge(coarse);
  EXPECT_EQ(world.rejected_merges(), 1u);
  EXPECT_EQ(world.log_odds_q8_at(1550, 50), WorldMap::kUnknown);
}

TEST(WorldMap, ManyMergesWhileDrivingAllocateNothing) {
  OccupancyGrid local(GridConfig{});
  WorldMap world(world_config(-3000, -3000, 300, 120, 50), local);
  std::vector<std::int8_t> out(300 * 120);
  GridInfo info;
  const RangerGeometry ranger{0, 0, 0, 0.26, 20, 4500};
  const hal::RangeReading z{1500, hal::RangeStatus::kValid, 0};
  Pose2D robot;
  ge::test::expect_no_allocations(
      [&] {
        const int frames = ge::test::steady_state_frames(1000);
        for (int i = 0; i < frames; ++i) {
          robot.x_mm = 10.0 * i;  // 10 m
          robot.yaw_rad = 0.3 * std::sin(0.01 * i);
          local.recentre(robot);
          local.integrate_sonar({&z, 1}, {&ranger, 1}, robot, nullptr);
          world.merge(local);
          if (i % 100 == 0) world.export_occupancy(out, info);
        }
      },
      "recentre + sonar + merge + export");
  // The last merge followed the last update: the world agrees with every local evidence cell.
  int occupied = 0;
  for_each_local_cell(local, [&](double x, double y, std::int16_t l) {
    if (l == OccupancyGrid::kUnknown) return;
    occupied += local.occupied_at(x, y) ? 1 : 0;
    EXPECT_EQ(world.log_odds_q8_at(x, y), l) << x << ", " << y;
  });
  EXPECT_GT(occupied, 0) << "the merges did real work";
  EXPECT_EQ(info.width, 300);
}

void expect_rejected_naming(const WorldMapConfig& c, const OccupancyGrid& local,
                            const std::string& field) {
  try {
    const WorldMap world(c, local);
    ADD_FAILURE() << "accepted a bad " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(WorldMap, ABadConfigIsRejectedWithTheFieldNamed) {
  const OccupancyGrid local(GridConfig{});  // 50 mm cells
  const WorldMapConfig good = world_config(0, 0, 10, 10, 100);
  EXPECT_NO_THROW(WorldMap(good, local));
  WorldMapConfig c = good;
  c.cell_mm = 75;  // not a multiple of 50
  expect_rejected_naming(c, local, "cell_mm");
  c.cell_mm = 25;  // finer than the local grid
  expect_rejected_naming(c, local, "cell_mm");
  c.cell_mm = 0;
  expect_rejected_naming(c, local, "cell_mm");
  c = good;
  c.width_cells = 0;
  expect_rejected_naming(c, local, "width_cells");
  c = good;
  c.height_cells = 0;
  expect_rejected_naming(c, local, "height_cells");
  c = good;
  c.width_cells = c.height_cells = 32768;  // 2 GB
  expect_rejected_naming(c, local, "width_cells x height_cells");
  c = good;
  c.origin_x_mm = std::nan("");
  expect_rejected_naming(c, local, "origin_x_mm");
  c = good;
  c.origin_y_mm = 2e9;
  expect_rejected_naming(c, local, "origin_y_mm");
}

}  // namespace
}  // namespace ge::mapping
