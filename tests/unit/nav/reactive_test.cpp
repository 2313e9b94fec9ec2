// The reactive layer: polar histogram from the map and the rangers, fused with the goal.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "host/nav/polar_histogram.hpp"
#include "tests/support/alloc_guard.hpp"

namespace ge::nav {
namespace {

// 4 m x 4 m free map, 50 mm cells, origin so that (0, 0) is its centre.
struct Room {
  std::vector<std::int8_t> cells = std::vector<std::int8_t>(80 * 80, 0);
  LocalMap map{cells, 80, 80, 50, -2000, -2000};
  void box(double x0, double y0, double x1, double y1) {
    for (int y = 0; y < 80; ++y) {
      for (int x = 0; x < 80; ++x) {
        const double cx = -2000 + (x + 0.5) * 50, cy = -2000 + (y + 0.5) * 50;
        if (cx >= x0 && cx <= x1 && cy >= y0 && cy <= y1)
          cells[static_cast<std::size_t>(y * 80 + x)] = 100;
      }
    }
  }
};

TEST(PolarHistogram, FreeMapLeavesEverySectorOpenAndTheGoalBearingAsIs) {
  Room room;
  PolarHistogram h({});
  h.build(&room.map, {}, {}, {}, 0);
  const ReactiveResult r = h.fuse(0.7);
  EXPECT_TRUE(r.goal_direction_free);
  EXPECT_DOUBLE_EQ(r.heading_rad, 0.7);
  EXPECT_DOUBLE_EQ(r.speed_factor, 1.0);
  EXPECT_DOUBLE_EQ(r.free_ahead_mm, 2000.0);
}

TEST(PolarHistogram, ObstacleAheadBlocksItsSectorsAndAvoidanceTurnsToTheNearestFree) {
  Room room;
  room.box(350, -150, 500, 150);  // a box just ahead, 350 mm from the robot's centre
  PolarHistogram h({});
  const Pose pose{0, 0, 0};
  h.build(&room.map, pose, {}, {}, 0);
  const ReactiveResult r = h.fuse(0.0);
  EXPECT_FALSE(r.goal_direction_free);
  EXPECT_FALSE(r.all_blocked);
  // The chosen heading clears the box (VFH+ enlargement asin(r / d) around its bearings).
  EXPECT_GT(std::fabs(r.heading_rad), 0.5);
  EXPECT_GE(h.clearance_mm()[h.sector_of(r.heading_rad)], 100.0);
  // Free distance ahead: the box face minus half the robot's length and the cell's extent.
  EXPECT_NEAR(r.free_ahead_mm, 375 - 200 - 0.71 * 50, 1.0);
  // Behind the robot nothing counts.
  EXPECT_EQ(h.density()[h.sector_of(kPi)], 0u);
}

TEST(PolarHistogram, FrameFollowsTheRobotYaw) {
  Room room;
  room.box(-150, 350, 150, 500);  // north of the robot
  PolarHistogram h({});
  h.build(&room.map, {0, 0, kPi / 2}, {}, {}, 0);  // robot facing north
  EXPECT_FALSE(h.fuse(0.0).goal_direction_free);
  EXPECT_LT(h.free_ahead_mm(), 200);
  h.build(&room.map, {0, 0, 0}, {}, {}, 0);  // facing east: box on the left
  EXPECT_TRUE(h.fuse(0.0).goal_direction_free);
  EXPECT_FALSE(h.fuse(kPi / 2).goal_direction_free);
}

TEST(PolarHistogram, DensityGrowsAndSpeedFallsAsTheObstacleNears) {
  PolarHistogram h({});
  double last_speed = 2;
  std::uint32_t last_density = 0;
  for (double x : {1800.0, 1400.0, 1000.0, 700.0}) {
    Room room;
    room.box(x - 300, 500, x, 700);  // to the front left, bearing stays clear of straight ahead
    h.build(&room.map, {}, {}, {}, 0);
    const double bearing = std::atan2(600, x - 150);
    const ReactiveResult r = h.fuse(bearing);
    const std::uint32_t d = h.density()[h.sector_of(bearing)];
    EXPECT_GT(d, last_density) << x;
    if (r.goal_direction_free) {
      EXPECT_LT(r.speed_factor, last_speed) << x;
    }
    last_density = d;
    last_speed = r.speed_factor;
  }
}

TEST(PolarHistogram, RangerEchoBlocksAndShortensTheFreeDistanceWithoutAMap) {
  PolarHistogram h({});
  const std::vector<RangerPlacement> rangers{{200, 0, 0, 4500, 0.26}};
  std::vector<hal::RangeReading> ranges{{150, hal::RangeStatus::kValid, 1'000'000}};
  h.build(nullptr, {}, ranges, rangers, 1'000'000);
  const ReactiveResult r = h.fuse(0.0);
  EXPECT_FALSE(r.goal_direction_free);
  // Echo 350 mm ahead of the centre, less the cone's half width there.
  EXPECT_NEAR(r.free_ahead_mm, 350 - 200 - 150 * std::tan(0.13), 1.0);
  // No echo, stale or not-yet readings add nothing.
  ranges[0].status = hal::RangeStatus::kNoEcho;
  h.build(nullptr, {}, ranges, rangers, 1'000'000);
  EXPECT_TRUE(h.fuse(0.0).goal_direction_free);
  ranges[0].status = hal::RangeStatus::kValid;
  h.build(nullptr, {}, ranges, rangers, 1'000'000 + 400'000'000);  // 400 ms later: stale
  EXPECT_TRUE(h.fuse(0.0).goal_direction_free);
}

TEST(PolarHistogram, SurroundedRobotIsAllBlocked) {
  Room room;
  room.box(-450, -450, 450, 450);
  room.box(-250, -250, 250, 250);
  for (int y = 0; y < 80; ++y) {
    for (int x = 0; x < 80; ++x) {
      const double cx = -2000 + (x + 0.5) * 50, cy = -2000 + (y + 0.5) * 50;
      if (std::hypot(cx, cy) < 300) room.cells[static_cast<std::size_t>(y * 80 + x)] = 0;
    }
  }
  PolarHistogram h({});
  h.build(&room.map, {}, {}, {}, 0);
  const ReactiveResult r = h.fuse(0.3);
  EXPECT_TRUE(r.all_blocked);
  EXPECT_EQ(r.speed_factor, 0.0);
}

TEST(PolarHistogram, BuildsWithoutAllocating) {
  Room room;
  room.box(500, -300, 800, 300);
  PolarHistogram h({});
  const std::vector<RangerPlacement> rangers{{200, 0, 0, 4500, 0.26}};
  const std::vector<hal::RangeReading> ranges{{900, hal::RangeStatus::kValid, 0}};
  test::expect_no_allocations(
      [&] {
        for (int i = 0; i < 200; ++i) {
          h.build(&room.map, {10.0 * i, 0, 0.01 * i}, ranges, rangers, 0);
          (void)h.fuse(0.1);
        }
      },
      "the polar histogram");
}

}  // namespace
}  // namespace ge::nav
