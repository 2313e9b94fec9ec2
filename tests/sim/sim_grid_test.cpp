// The grid stage in the simulated world, in lockstep: the robot drives toward a box and
// turns away while the app publishes its pose; the box is mapped at its world position and
// stays there through the drive and the turn (scrolling and rotation against the simulator's
// ground truth), the floor before it reads free, and the sonar cones are fused.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hal/sim/sim_camera.hpp"
#include "hal/sim/sim_world.hpp"
#include "host/app/drivers.hpp"
#include "host/app/perception_pipeline.hpp"
#include "host/app/robot_config.hpp"
#include "sim_test_support.hpp"

namespace ge::app {
namespace {

namespace sim = hal::sim;

TEST(SimGrid, TheRobotFilesGridKeysReachTheGridStage) {
  RobotConfig config = default_robot_config();
  config.grid.size_mm = 6000;
  config.grid.cell_mm = 100;
  config.grid.occupied_probability = 0.8;
  config.grid.obstacle_fraction = 0.4;
  config.grid.trusted_range_mm = 2500;
  config.grid.occlusion_band_mm = 250;
  const pipeline::GridStageConfig g = grid_stage_config(config, vision::CameraGeometry{});
  EXPECT_EQ(g.grid.size_cells, 60);
  EXPECT_EQ(g.grid.cell_mm, 100);
  EXPECT_DOUBLE_EQ(g.grid.occupied_probability, 0.8);
  EXPECT_DOUBLE_EQ(g.grid.obstacle_fraction, 0.4);
  EXPECT_EQ(g.grid.trusted_range_mm, 2500);
  EXPECT_EQ(g.grid.occlusion_band_mm, 250);
}

TEST(SimGrid, ABoxIsMappedWhereItStandsAndStaysThereWhileTheRobotDrivesAndTurns) {
  RobotConfig config = default_robot_config();
  config.camera.driver = config.rangers.driver = config.imu.driver = config.motors.driver = "sim";
  config.camera.width = 320;  // small frames keep the test fast; working 160 x 120
  config.camera.height = 240;
  config.pipeline.working_width = 160;
  config.pipeline.working_height = 120;
  config.camera.fps = 10;
  sim::World world = test::quiet_world();
  world.obstacles.push_back(test::box_at(1500, 0, 300, 600, 400));  // face at x = 1350
  // 1.5 s ahead at 200 mm/s, then turn left on the spot for 2 s.
  world.path = {sim::PathSegment{200, 200, 1.5}, sim::PathSegment{-150, 150, 2.0}};
  core::ManualClock clock;
  const core::MonotonicClock timing;
  sim::SimWorld sim_world(world, sim_base_model(config), clock);
  Drivers d = make_drivers(config, clock, {.pace_camera = true, .sim_world = &sim_world});
  ASSERT_TRUE(d.camera->start().ok());
  ASSERT_TRUE(d.motors->enable().ok());
  PerceptionPipeline pipeline(config, *d.camera, clock, timing, {});
  ASSERT_TRUE(pipeline.has_grid());
  std::vector<hal::RangeReading> ranges(d.rangers->count());
  std::uint64_t cursor = 0;
  core::LatestValue<pipeline::GridSnapshot>::Read read{};
  int frames_with_box = 0, frames = 0;
  for (int i = 0; i < 35; ++i) {
    double l = 0, r = 0;
    sim::path_command(world.path, sim_world.time_s(), l, r);
    (void)d.motors->set_velocity({static_cast<std::int32_t>(l), static_cast<std::int32_t>(r)});
    sim_world.step(core::kNanosPerSecond / config.camera.fps);
    ASSERT_TRUE(d.rangers->read(ranges).ok());
    pipeline::RangeState rs;
    rs.count = static_cast<std::uint32_t>(ranges.size());
    std::copy(ranges.begin(), ranges.end(), rs.readings.begin());
    pipeline.range_channel().publish(rs);
    const sim::BaseState& b = sim_world.base();  // true pose: the test is about the map
    pipeline.pose_channel().publish({{b.x_mm, b.y_mm, b.yaw_rad}, clock.now_ns()});
    if (!pipeline.step_once()) continue;
    ASSERT_TRUE(pipeline.grid_channel().read(read, cursor));
    ++frames;
    const mapping::OccupancyGrid& grid = pipeline.grid()->grid();
    if (i >= 4) {
      // The box's face cells (x 1350..1400) are occupied, in the world frame, every frame.
      const bool face = grid.occupied_at(1375, 25) || grid.occupied_at(1375, -25);
      if (face) ++frames_with_box;
      EXPECT_TRUE(face) << "frame " << i << ", robot at " << b.x_mm << ", " << b.y_mm << ", yaw "
                        << b.yaw_rad;
      // The floor between the robot's start and the box is free.
      EXPECT_FALSE(grid.occupied_at(900, 0)) << "frame " << i;
      EXPECT_LT(grid.log_odds_q8_at(900, 0), 0) << "frame " << i;
    }
  }
  EXPECT_GE(frames, 30);
  EXPECT_GE(frames_with_box, 25);
  // The snapshot agrees with the grid and carries the pose it was built at.
  const pipeline::GridSnapshot& s = read.value;
  EXPECT_EQ(s.info.width, 80);
  EXPECT_NEAR(s.pose.yaw_rad, sim_world.base().yaw_rad, 0.2);
  const int col = static_cast<int>(std::floor((1375 - s.info.origin_x_mm) / 50));
  const int row = static_cast<int>(std::floor((25 - s.info.origin_y_mm) / 50));
  const int row2 = static_cast<int>(std::floor((-25 - s.info.origin_y_mm) / 50));
  EXPECT_GE(std::max(s.cells[static_cast<std::size_t>(row * 80 + col)],
                     s.cells[static_cast<std::size_t>(row2 * 80 + col)]),
            90);
  EXPECT_GT(sim_world.base().yaw_rad, 1.0) << "the robot did turn";
}

// A wide-angle webcam's barrel lens (k1 = -0.35) renders a box near the image's left edge
// closer to the centre than a pinhole would; the frames are not undistorted, so the camera
// cells must undo the lens (vision/ground_projection.hpp). The robot stands still; the box's
// near face is mapped in its cells, and the floor cells between the box and the centre line,
// where a pinhole model would put the face, stay free.
TEST(SimGrid, ABoxAtTheImageEdgeIsMappedWhereItStandsThroughABarrelLens) {
  RobotConfig config = default_robot_config();
  config.camera.driver = config.rangers.driver = config.imu.driver = config.motors.driver = "sim";
  config.rangers.driver = "none";  // the camera alone: the sonars would mark the face anyway
  config.camera.width = 320;
  config.camera.height = 240;
  config.pipeline.working_width = 320;
  config.pipeline.working_height = 240;
  config.camera.fps = 10;
  CameraIntrinsics lens;
  lens.fx = lens.fy = 228.0;  // 70 degrees across
  lens.cx = 159.5;
  lens.cy = 119.5;
  lens.distortion = {-0.35, 0.10, 0.0, 0.0, 0.0};
  config.camera.intrinsics = lens;
  sim::World world = test::quiet_world();
  // Face at x = 1200, from y = 500 to 900: 23 to 37 degrees left of the axis.
  world.obstacles.push_back(test::box_at(1350, 700, 300, 400, 400));
  core::ManualClock clock;
  const core::MonotonicClock timing;
  sim::SimWorld sim_world(world, sim_base_model(config), clock);
  Drivers d = make_drivers(config, clock, {.pace_camera = true, .sim_world = &sim_world});
  ASSERT_TRUE(d.camera->start().ok());
  PerceptionPipeline pipeline(config, *d.camera, clock, timing, {});
  ASSERT_TRUE(pipeline.has_grid());
  int frames = 0;
  for (int i = 0; i < 12; ++i) {
    sim_world.step(core::kNanosPerSecond / config.camera.fps);
    pipeline.pose_channel().publish({{0, 0, 0}, clock.now_ns()});
    if (pipeline.step_once()) ++frames;
  }
  ASSERT_GE(frames, 10);
  const mapping::OccupancyGrid& grid = pipeline.grid()->grid();
  int face_cells = 0;
  for (double y = 575; y <= 825; y += 50) face_cells += grid.occupied_at(1225, y) ? 1 : 0;
  EXPECT_GE(face_cells, 4) << "of the 6 cells along the box's face";
  for (double x = 1025; x <= 1175; x += 50) {
    for (double y = 325; y <= 475; y += 50) {
      EXPECT_FALSE(grid.occupied_at(x, y)) << "floor cell " << x << ", " << y;
    }
  }
}

}  // namespace
}  // namespace ge::app
