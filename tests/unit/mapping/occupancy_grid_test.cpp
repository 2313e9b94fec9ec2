// The fixed-point log-odds grid: the standard update against a double reference, saturation,
// the ROS export convention, scrolling with odometry (drive and turn) and the camera update.

#include "host/mapping/occupancy_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "host/mapping/camera_cells.hpp"
#include "mapping_test_support.hpp"

namespace ge::mapping {
namespace {

double logit(double p) {
  return std::log(p / (1 - p));
}

TEST(LogOddsQ8, HitAndMissIncrementsAreTheLogitsOfTheSensorModelInQ8) {
  const OccupancyGrid grid(GridConfig{});
  EXPECT_EQ(grid.camera_hit_q8(), std::lround(logit(0.7) * 256));
  EXPECT_EQ(grid.camera_miss_q8(), std::lround(logit(0.4) * 256));
  EXPECT_EQ(grid.max_log_odds_q8(), std::lround(logit(0.99) * 256));
  EXPECT_GE(grid.occupied_threshold_q8() / 256.0, logit(0.9));
  EXPECT_LT((grid.occupied_threshold_q8() - 1) / 256.0, logit(0.9));
}

TEST(LogOddsQ8, UpdatesFollowTheDoubleReferenceWithinRoundingUntilTheyClamp) {
  const OccupancyGrid grid(GridConfig{});
  const double lmax = logit(0.99);
  std::int16_t q = OccupancyGrid::kUnknown;
  double ref = 0;
  // A mixed sequence of hits and misses, as a flickering cell sees.
  for (int i = 0; i < 200; ++i) {
    const bool hit = (i * 7) % 5 < 3;
    q = OccupancyGrid::updated(q, hit ? grid.camera_hit_q8() : grid.camera_miss_q8(),
                               grid.max_log_odds_q8());
    ref = std::clamp(ref + (hit ? logit(0.7) : logit(0.4)), -lmax, lmax);
    // Each step rounds by at most half a Q8 unit; clamping resets the error.
    EXPECT_NEAR(q / 256.0, ref, 0.5 / 256 * 30) << "step " << i;
  }
}

TEST(LogOddsQ8, SaturatesAtTheClampBothWaysAndRecoversInABoundedNumberOfUpdates) {
  const OccupancyGrid grid(GridConfig{});
  std::int16_t q = 0;
  for (int i = 0; i < 10000; ++i) q = OccupancyGrid::updated(q, 32767, grid.max_log_odds_q8());
  EXPECT_EQ(q, grid.max_log_odds_q8());
  int misses = 0;
  while (q >= grid.occupied_threshold_q8()) {
    q = OccupancyGrid::updated(q, grid.camera_miss_q8(), grid.max_log_odds_q8());
    ++misses;
  }
  // From the clamp (logit 0.99 = 4.6) to below 90% (2.2) at 0.405 a miss: 6 misses.
  EXPECT_EQ(misses, 6);
  for (int i = 0; i < 10000; ++i) q = OccupancyGrid::updated(q, -32768, grid.max_log_odds_q8());
  EXPECT_EQ(q, -grid.max_log_odds_q8());
}

TEST(OccupancyGrid, StartsUnknownAndExportsMinusOneInTheRosLayout) {
  const OccupancyGrid grid(GridConfig{});
  std::vector<std::int8_t> out(80 * 80, 7);
  GridInfo info;
  grid.export_occupancy(out, info);
  EXPECT_EQ(info.width, 80);
  EXPECT_EQ(info.height, 80);
  EXPECT_EQ(info.cell_mm, 50);
  for (std::int8_t v : out) EXPECT_EQ(v, -1);
  std::vector<std::int8_t> small(10);
  grid.export_occupancy(small, info);
  EXPECT_EQ(info.width, 0) << "a buffer too small is refused";
}

// A sonar-free, camera-free way to set one cell: a zero-width cone along +x hitting it.
void mark_occupied_ahead(OccupancyGrid& grid, const Pose2D& robot, std::uint32_t range_mm) {
  const RangerGeometry ranger{0, 0, 0, 0.1, 20, 4500};
  const hal::RangeReading z{range_mm, hal::RangeStatus::kValid, 0};
  for (int i = 0; i < 10; ++i) grid.integrate_sonar({&z, 1}, {&ranger, 1}, robot, nullptr);
}

TEST(OccupancyGrid, ExportRowZeroIsTheLowestWorldYAndColumnZeroTheLowestX) {
  OccupancyGrid grid(GridConfig{});
  const Pose2D robot{1030, -480, std::numbers::pi / 2};  // facing +y
  grid.recentre(robot);
  mark_occupied_ahead(grid, robot, 800);  // obstacle at world (1030, 320)
  ASSERT_TRUE(grid.occupied_at(1030, 320));
  std::vector<std::int8_t> out(80 * 80);
  GridInfo info;
  grid.export_occupancy(out, info);
  const int col = static_cast<int>(std::floor((1030 - info.origin_x_mm) / 50));
  const int row = static_cast<int>(std::floor((320 - info.origin_y_mm) / 50));
  EXPECT_GE(out[static_cast<std::size_t>(row * 80 + col)], 90);
  EXPECT_EQ(info.origin_x_mm, (std::floor(1030 / 50.0) - 40) * 50);
  EXPECT_EQ(info.origin_y_mm, (std::floor(-480 / 50.0) - 40) * 50);
  // The cells between the robot and the echo were cleared.
  const int free_row = static_cast<int>(std::floor((-100 - info.origin_y_mm) / 50));
  EXPECT_GE(out[static_cast<std::size_t>(free_row * 80 + col)], 0);
  EXPECT_LT(out[static_cast<std::size_t>(free_row * 80 + col)], 50);
}

TEST(OccupancyGrid, ScrollingKeepsAStaticObstacleAtItsWorldPositionWhileDrivingAndTurning) {
  OccupancyGrid grid(GridConfig{});
  Pose2D robot{0, 0, 0};
  grid.recentre(robot);
  mark_occupied_ahead(grid, robot, 1500);  // obstacle at world (1500, 0)
  const std::int16_t before = grid.log_odds_q8_at(1500, 0);
  ASSERT_TRUE(grid.occupied_at(1500, 0));
  // Drive a square-ish path: 1.2 m along x, turning, sideways in y, back; never seeing it.
  for (int step = 0; step < 240; ++step) {
    if (step < 60)
      robot.x_mm += 20;
    else if (step < 120)
      robot.yaw_rad += std::numbers::pi / 120;
    else if (step < 180)
      robot.y_mm -= 25;
    else
      robot.yaw_rad -= std::numbers::pi / 60, robot.x_mm -= 10;
    grid.recentre(robot);
    ASSERT_TRUE(grid.occupied_at(1500, 0)) << "step " << step;
    EXPECT_EQ(grid.log_odds_q8_at(1500, 0), before);
    EXPECT_FALSE(grid.occupied_at(1500 - 200, 0));
    EXPECT_FALSE(grid.occupied_at(1500, 0 + 100));
  }
}

TEST(OccupancyGrid, TheFootprintIsClearedExactlyWhereCellCentresLieUnderTheRobot) {
  // Against a double reference of the rotated rectangle, for poses with both signs of x and
  // y, turned by every octant and in between; cells within 1 mm of the edge may go either way.
  for (const Pose2D robot :
       {Pose2D{0, 0, 0}, Pose2D{-1234, 567, 0.3}, Pose2D{2020, -3030, 2.2},
        Pose2D{-75, -75, -std::numbers::pi / 4}, Pose2D{610, 40, std::numbers::pi}}) {
    OccupancyGrid grid(GridConfig{});
    grid.recentre(robot);
    mark_occupied_ahead(grid, robot, 800);  // outside the footprint: must stay
    const double c = grid.config().cell_mm;
    std::vector<std::int16_t> before;
    for (std::int32_t wy = grid.origin_row(); wy < grid.origin_row() + grid.size(); ++wy)
      for (std::int32_t wx = grid.origin_col(); wx < grid.origin_col() + grid.size(); ++wx)
        before.push_back(grid.log_odds_q8_at((wx + 0.5) * c, (wy + 0.5) * c));
    const std::uint32_t n = grid.clear_footprint(robot, 200, 175);
    std::uint32_t inside = 0;
    std::size_t k = 0;
    for (std::int32_t wy = grid.origin_row(); wy < grid.origin_row() + grid.size(); ++wy) {
      for (std::int32_t wx = grid.origin_col(); wx < grid.origin_col() + grid.size(); ++wx) {
        const double x = (wx + 0.5) * c, y = (wy + 0.5) * c;
        const std::int16_t was = before[k++];
        const double a =
            (x - robot.x_mm) * std::cos(robot.yaw_rad) + (y - robot.y_mm) * std::sin(robot.yaw_rad);
        const double b =
            (y - robot.y_mm) * std::cos(robot.yaw_rad) - (x - robot.x_mm) * std::sin(robot.yaw_rad);
        const double margin = std::max(std::fabs(a) - 200, std::fabs(b) - 175);
        if (std::fabs(margin) < 1.0) {
          if (grid.log_odds_q8_at(x, y) != was) ++inside;
          continue;
        }
        if (margin < 0) {
          ++inside;
          EXPECT_EQ(grid.log_odds_q8_at(x, y), -grid.max_log_odds_q8()) << x << ", " << y;
        } else {
          EXPECT_EQ(grid.log_odds_q8_at(x, y), was) << x << ", " << y;
        }
      }
    }
    EXPECT_EQ(n, inside);
    EXPECT_GE(n, 48u);  // 400 x 350 mm of 50 mm cells: 8 x 7 = 56 centres, fewer when turned
    EXPECT_TRUE(grid.occupied_at(robot.x_mm + 800 * std::cos(robot.yaw_rad),
                                 robot.y_mm + 800 * std::sin(robot.yaw_rad)));
  }
  OccupancyGrid grid(GridConfig{});
  EXPECT_EQ(grid.clear_footprint({0, 0, 0}, 0, 175), 0u);
  EXPECT_EQ(grid.clear_footprint({NAN, 0, 0}, 200, 175), 0u);
}

TEST(OccupancyGrid, CellsThatEnterTheWindowAreUnknownNotLeftOversOfTheCellsThatLeft) {
  OccupancyGrid grid(GridConfig{});
  Pose2D robot{0, 0, 0};
  grid.recentre(robot);
  mark_occupied_ahead(grid, robot, 1900);  // near the window's +x edge
  ASSERT_TRUE(grid.occupied_at(1900, 0));
  // Drive 1 m toward -x: the obstacle leaves the window; its storage is reused by the
  // cells entering at -x, which must read unknown.
  robot.x_mm = -1000;
  grid.recentre(robot);
  EXPECT_FALSE(grid.occupied_at(1900, 0));
  std::vector<std::int8_t> out(80 * 80);
  GridInfo info;
  grid.export_occupancy(out, info);
  for (std::int8_t v : out) EXPECT_LT(v, 50);
  for (int col = 0; col < 20; ++col) EXPECT_EQ(out[static_cast<std::size_t>(40 * 80 + col)], -1);
  // Far jumps clear everything.
  robot.x_mm = 1e6;
  grid.recentre(robot);
  grid.export_occupancy(out, info);
  for (std::int8_t v : out) EXPECT_EQ(v, -1);
}

// The camera path: a box's floor footprint drawn into the mask as obstacle, seen from
// several poses while driving and turning; it lands at its world position.
TEST(OccupancyGrid, CameraObservationsPlaceABoxAtItsWorldPositionFromEveryPose) {
  const vision::CameraGeometry g = test::demo_camera();
  // The box is drawn as a flat 300 mm footprint on the floor (no face rising above its
  // base), so the whole footprint must count, not just the occlusion band behind its base.
  GridConfig cfg;
  cfg.occlusion_band_mm = 400;
  const CameraCellProjector projector(g, 320, 240, cfg);
  CameraObservation obs = projector.make_observation();
  OccupancyGrid grid(cfg);
  const double bx0 = 1200, bx1 = 1500, by0 = -100, by1 = 200;  // world footprint
  Pose2D robot{0, 0, 0};
  for (int step = 0; step < 12; ++step) {
    robot.x_mm = 40.0 * step;
    robot.yaw_rad = 0.03 * step;  // turning left while driving
    const double c = std::cos(robot.yaw_rad), s = std::sin(robot.yaw_rad);
    const test::Mask m = test::draw_mask(g, 320, 240, [&](double x, double y) {
      const double wx = robot.x_mm + c * x - s * y, wy = robot.y_mm + s * x + c * y;
      return wx >= bx0 && wx < bx1 && wy >= by0 && wy < by1;
    });
    ASSERT_TRUE(projector.observe(m.view(), obs));
    grid.recentre(robot);
    grid.integrate_camera(obs, robot);
  }
  // Inside the footprint (a cell clear of its edges): occupied; well outside: free.
  for (double x = 1250; x <= 1450; x += 50) {
    for (double y = -50; y <= 150; y += 50) {
      EXPECT_TRUE(grid.occupied_at(x + 25, y + 25)) << x << ", " << y;
    }
  }
  for (double x : {700.0, 900.0}) EXPECT_LT(grid.log_odds_q8_at(x, 50), 0) << x;
  EXPECT_LT(grid.log_odds_q8_at(1350, 500), 0);
  EXPECT_EQ(grid.log_odds_q8_at(-500, 0), OccupancyGrid::kUnknown) << "behind the camera";
}

// One camera cell under world cell (0, 0) as seen from the origin: a 5 x 5 observation of
// 50 mm cells centred there, with fraction f (Q8) at its middle and free elsewhere.
CameraObservation one_cell_observation(std::uint16_t f) {
  CameraObservation obs;
  obs.cols = obs.rows = 5;
  obs.cell_mm = 50;
  obs.x0_mm = obs.y0_mm = -100;  // cell (2, 2) covers [0, 50) x [0, 50)
  obs.fraction_q8.assign(25, 0);
  obs.fraction_q8[2 * 5 + 2] = f;
  return obs;
}

TEST(OccupancyGrid, ASteadyCameraOnlyObstacleBlocksOnItsFourthFrameAndFlickerNeverBlocks) {
  GridConfig c;
  c.size_cells = 20;
  const Pose2D robot{0, 0, 0};
  const CameraObservation hit = one_cell_observation(256), miss = one_cell_observation(0);
  // Steady camera-only evidence: two weak steps logit(0.6) = 104 Q8, then the full 217 Q8 from
  // the 3rd consecutive hit on: 425 after 3 frames, 642 after 4, past the 90% threshold
  // (563 Q8) on the 4th frame, one frame later than with the full hit throughout.
  OccupancyGrid grid(c);
  EXPECT_EQ(grid.camera_only_hit_q8(), std::lround(logit(0.6) * 256));
  std::vector<std::int16_t> trace;
  while (!grid.occupied_at(25, 25) && trace.size() < 100) {
    grid.integrate_camera(hit, robot);
    trace.push_back(grid.log_odds_q8_at(25, 25));
  }
  const std::int16_t w = grid.camera_only_hit_q8(), f = grid.camera_hit_q8();
  EXPECT_EQ(trace, (std::vector<std::int16_t>{w, static_cast<std::int16_t>(2 * w),
                                              static_cast<std::int16_t>(2 * w + f),
                                              static_cast<std::int16_t>(2 * w + 2 * f)}));
  // Flicker: obstacle in 2 consecutive frames of every 5 (a tile under changing light). With
  // the full hit that gains 122 Q8 every 5 frames and blocks within 25; now it loses 104.
  OccupancyGrid flicker(c);
  for (int i = 0; i < 100; ++i) {
    flicker.integrate_camera(i % 5 < 2 ? hit : miss, robot);
    EXPECT_FALSE(flicker.occupied_at(25, 25)) << "frame " << i;
  }
  // A miss ends the run: the next hit is weak again.
  OccupancyGrid broken(c);
  for (const CameraObservation* o : {&hit, &hit, &hit, &miss}) broken.integrate_camera(*o, robot);
  const std::int16_t before = broken.log_odds_q8_at(25, 25);
  broken.integrate_camera(hit, robot);
  EXPECT_EQ(broken.log_odds_q8_at(25, 25), before + w);
  // camera_steady_frames = 0 turns the exception off: every camera-only hit is weak.
  c.camera_steady_frames = 0;
  OccupancyGrid weak(c);
  for (int i = 0; i < 5; ++i) weak.integrate_camera(hit, robot);
  EXPECT_EQ(weak.log_odds_q8_at(25, 25), 5 * w);
}

TEST(OccupancyGrid, WhereARangerEchoedTheCameraKeepsItsFullWeight) {
  GridConfig c;
  c.size_cells = 20;
  const Pose2D robot{0, 0, 0};
  // A sonar 400 mm behind the cell, looking at it, echoing at its centre: the echo arc
  // covers cell (0, 0).
  RangerGeometry ranger;
  ranger.x_mm = -375;
  ranger.y_mm = 25;
  const hal::RangeReading echo{400, hal::RangeStatus::kValid, 0};
  OccupancyGrid grid(c);
  grid.integrate_sonar({&echo, 1}, {&ranger, 1}, robot, nullptr);
  ASSERT_GT(grid.log_odds_q8_at(25, 25), 0);
  const std::int16_t after_echo = grid.log_odds_q8_at(25, 25);
  const CameraObservation hit = one_cell_observation(256);
  grid.integrate_camera(hit, robot);  // the first camera hit, yet full
  EXPECT_EQ(grid.log_odds_q8_at(25, 25), after_echo + grid.camera_hit_q8());
  // A cone that later reads free there (no echo before 1 m) takes the mark away again; the
  // camera's run of hits ends too.
  const CameraObservation miss = one_cell_observation(0);
  grid.integrate_camera(miss, robot);
  const hal::RangeReading far{1000, hal::RangeStatus::kValid, 0};
  grid.integrate_sonar({&far, 1}, {&ranger, 1}, robot, nullptr);
  const std::int16_t after_free = grid.log_odds_q8_at(25, 25);
  grid.integrate_camera(hit, robot);
  EXPECT_EQ(grid.log_odds_q8_at(25, 25), after_free + grid.camera_only_hit_q8());
  // Scrolling the cell out and back in forgets both the mark and the run.
  grid.integrate_sonar({&echo, 1}, {&ranger, 1}, robot, nullptr);
  grid.recentre(Pose2D{5000, 0, 0});
  grid.recentre(robot);
  ASSERT_EQ(grid.log_odds_q8_at(25, 25), OccupancyGrid::kUnknown);
  grid.integrate_camera(hit, robot);
  EXPECT_EQ(grid.log_odds_q8_at(25, 25), grid.camera_only_hit_q8());
}

// A floor-coloured obstacle: the camera calls its cell floor every frame while a ranger
// echoes on it. The echo keeps half its weight where the camera sees (a free cone a
// quarter), so the cell is not made free: logit(0.7) / 2 = 108 Q8 against the camera's
// logit(0.4) = -104 a frame. With a quarter for the echo too it went free (-50 a frame).
TEST(OccupancyGrid, WhereTheRangersEchoTheCameraAloneDoesNotMakeTheCellFree) {
  GridConfig c;
  c.size_cells = 20;
  const Pose2D robot{0, 0, 0};
  RangerGeometry ranger;  // 400 mm behind cell (0, 0), looking at it
  ranger.x_mm = -375;
  ranger.y_mm = 25;
  const hal::RangeReading echo{400, hal::RangeStatus::kValid, 0};
  const CameraObservation floor = one_cell_observation(0);
  OccupancyGrid grid(c);
  for (int i = 0; i < 20; ++i) {
    grid.integrate_camera(floor, robot);
    grid.integrate_sonar({&echo, 1}, {&ranger, 1}, robot, &floor);
    EXPECT_GE(grid.log_odds_q8_at(25, 25), 0) << "frame " << i;
  }
  const auto hit = static_cast<std::int32_t>(std::lround(logit(0.7) * 256));
  const auto miss = static_cast<std::int32_t>(std::lround(logit(0.4) * 256));
  OccupancyGrid once(c);
  once.integrate_sonar({&echo, 1}, {&ranger, 1}, robot, &floor);
  EXPECT_EQ(once.log_odds_q8_at(25, 25), hit * 128 / 256);
  // A free cone over a cell the camera sees keeps its quarter (no echo before 1 m).
  const hal::RangeReading far{1000, hal::RangeStatus::kValid, 0};
  OccupancyGrid cone(c);
  cone.integrate_sonar({&far, 1}, {&ranger, 1}, robot, &floor);
  EXPECT_EQ(cone.log_odds_q8_at(25, 25), miss * 64 / 256);
  // The old rule, a quarter for the echo as well: the camera wins.
  c.sonar_echo_weight_where_camera_sees = 0.25;
  OccupancyGrid quarter(c);
  for (int i = 0; i < 20; ++i) {
    quarter.integrate_camera(floor, robot);
    quarter.integrate_sonar({&echo, 1}, {&ranger, 1}, robot, &floor);
  }
  EXPECT_LT(quarter.log_odds_q8_at(25, 25), 0);
}

TEST(OccupancyGrid, ABadConfigIsRejectedWithTheKeyNamed) {
  GridConfig c;
  c.size_cells = 2;
  EXPECT_THROW(OccupancyGrid{c}, std::invalid_argument);
  c = GridConfig{};
  c.occupied_probability = 0.995;  // above the clamp
  try {
    OccupancyGrid grid(c);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("clamp_probability"), std::string::npos);
  }
}

}  // namespace
}  // namespace ge::mapping
