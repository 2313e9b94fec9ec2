// What `groundeye calibrate` wrote from the rendered pictures (tests/app/CMakeLists.txt runs
// it first), against the camera the pictures were rendered with (chessboard_views.hpp).
// Tolerances: focal lengths and principal point within 1%, k1 within 0.02 and k2 within 0.05
// (2 grey levels of noise in 8 views); height and position within 1 cm, angles within 0.5
// degree.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "host/app/camera_file.hpp"
#include "host/app/robot_config.hpp"
#include "tests/app/chessboard_views.hpp"

namespace ge::app {
namespace {

const std::filesystem::path kDir{GE_CALIB_DIR};

TEST(CalibrationRecovers, TheSimulatorsIntrinsics) {
  const CameraFile file = read_camera_file((kDir / "camera.yaml").string());
  const hal::sim::CameraModel truth = test::test_camera();
  EXPECT_EQ(file.width, truth.width);
  EXPECT_EQ(file.height, truth.height);
  const CameraIntrinsics& k = file.intrinsics;
  EXPECT_NEAR(k.fx, truth.fx, 0.01 * truth.fx);
  EXPECT_NEAR(k.fy, truth.fy, 0.01 * truth.fy);
  EXPECT_NEAR(k.cx, truth.cx, 0.01 * truth.cx);
  EXPECT_NEAR(k.cy, truth.cy, 0.01 * truth.cy);
  EXPECT_NEAR(k.distortion[0], truth.distortion[0], 0.02) << "k1: barrel, about -0.28";
  EXPECT_NEAR(k.distortion[1], truth.distortion[1], 0.05) << "k2";
  EXPECT_NEAR(k.distortion[2], truth.distortion[2], 0.002) << "p1";
  EXPECT_NEAR(k.distortion[3], truth.distortion[3], 0.002) << "p2";
}

TEST(CalibrationRecovers, TheSimulatorsMountFromTheFloorBoard) {
  const RobotConfig robot = load_robot_config_file((kDir / "robot.yaml").string());
  const hal::sim::CameraModel truth = test::test_camera();
  const CameraMount& m = robot.camera.mount;
  EXPECT_NEAR(m.height_mm, truth.height_mm, 10.0);
  EXPECT_NEAR(m.pitch_deg, truth.pitch_deg, 0.5);
  EXPECT_NEAR(m.yaw_deg, truth.yaw_deg, 0.5);
  EXPECT_NEAR(m.x_mm, truth.x_mm, 10.0);
  EXPECT_NEAR(m.y_mm, truth.y_mm, 10.0);
}

}  // namespace
}  // namespace ge::app
