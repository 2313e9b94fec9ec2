// The hot path allocates nothing: 1000 steady-state frames of camera projection, grid update,
// scrolling, sonar fusion, obstacle feature points, visual sonar and export.

#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "host/mapping/camera_cells.hpp"
#include "host/mapping/occupancy_grid.hpp"
#include "host/mapping/visual_sonar.hpp"
#include "mapping_test_support.hpp"
#include "tests/support/alloc_guard.hpp"

namespace ge::mapping {
namespace {

TEST(MappingHotPath, ThousandFramesOfProjectionGridSonarAndExportAllocateNothing) {
  const vision::CameraGeometry g = test::demo_camera();
  const GridConfig cfg;
  const CameraCellProjector projector(g, 320, 240, cfg);
  CameraObservation obs = projector.make_observation();
  const VisualSonar sonar(g, 320, 240, {});
  VisualSonarBins bins;
  OccupancyGrid grid(cfg);
  const test::Mask m = test::draw_mask(
      g, 320, 240, [](double x, double y) { return x > 1500 && x < 1800 && y > -200 && y < 300; });
  const std::array<RangerGeometry, 2> rangers{RangerGeometry{180, 60, 0, 0.26, 20, 4500},
                                              RangerGeometry{180, -60, 0, 0.26, 20, 4500}};
  std::array<hal::RangeReading, 2> ranges{hal::RangeReading{1400, hal::RangeStatus::kValid, 0},
                                          hal::RangeReading{0, hal::RangeStatus::kNoEcho, 0}};
  const std::array<FeaturePoint, 2> features{FeaturePoint{900, 100, 80},
                                             FeaturePoint{1200, -50, 150}};
  std::vector<std::int8_t> out(static_cast<std::size_t>(cfg.size_cells * cfg.size_cells));
  GridInfo info;
  Pose2D robot;
  std::uint64_t occupied = 0;
  ge::test::expect_no_allocations(
      [&] {
        for (int i = 0; i < ge::test::steady_state_frames(1000); ++i) {
          robot.x_mm = 3.0 * i;
          robot.yaw_rad = 0.001 * i;
          grid.recentre(robot);
          if (!projector.observe(m.view(), obs)) return;
          grid.integrate_camera(obs, robot);
          grid.integrate_sonar(ranges, rangers, robot, &obs);
          grid.integrate_features(features, robot);
          sonar.measure(m.view(), bins);
          grid.export_occupancy(out, info);
          occupied += grid.occupied_at(robot.x_mm + 1600, robot.y_mm) ? 1 : 0;
        }
      },
      "projection + grid + sonar + features + export");
  EXPECT_GT(occupied, 0u) << "the frames did real work";
}

}  // namespace
}  // namespace ge::mapping
