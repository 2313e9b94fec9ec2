// Camera files (host/app/camera_file.hpp), camera.calibration in robot files, and the floor
// geometry of calibration checked against OpenCV (getPerspectiveTransform, warpPerspective,
// undistortPoints) and the simulator's own projection (hal/sim/camera_model.hpp).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <string>

#include <unistd.h>

#include "hal/sim/camera_model.hpp"
#include "host/app/camera_file.hpp"
#include "host/app/robot_config.hpp"
#include "tests/app/chessboard_views.hpp"

namespace ge::app {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const std::filesystem::path kData{GE_TEST_DATA_DIR};

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string parse_error(const std::string& yaml) {
  try {
    (void)parse_camera_file(yaml, "cam.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError for:\n" << yaml;
  return {};
}

const std::string& ros_text() {
  static const std::string text = read_text(kData / "ros_camera_info.yaml");
  return text;
}

// --- Camera files ----------------------------------------------------------------------------

TEST(CameraFile, AFileWrittenByRosCameraCalibrationLoads) {
  const CameraFile f = read_camera_file((kData / "ros_camera_info.yaml").string());
  EXPECT_EQ(f.camera_name, "narrow_stereo");
  EXPECT_EQ(f.width, 640u);
  EXPECT_EQ(f.height, 480u);
  EXPECT_DOUBLE_EQ(f.intrinsics.fx, 630.09955);
  EXPECT_DOUBLE_EQ(f.intrinsics.fy, 630.35844);
  EXPECT_DOUBLE_EQ(f.intrinsics.cx, 318.42168);
  EXPECT_DOUBLE_EQ(f.intrinsics.cy, 237.89231);
  EXPECT_DOUBLE_EQ(f.intrinsics.distortion[0], 0.094353);
  EXPECT_DOUBLE_EQ(f.intrinsics.distortion[3], -0.001079);
  EXPECT_DOUBLE_EQ(f.rectification[4], 1.0);
  EXPECT_DOUBLE_EQ(f.projection[0], 639.22064);
  EXPECT_DOUBLE_EQ(f.projection[6], 237.12484);
}

TEST(CameraFile, WhatIsWrittenReadsBackTheSame) {
  CameraFile f;
  f.camera_name = "webcam";
  f.width = 1280;
  f.height = 720;
  f.intrinsics = {1001.25, 999.5, 641.75, 359.125, {-0.31, 0.12, 0.0011, -0.0007, -0.02}};
  const CameraFile back = parse_camera_file(camera_file_text(f), "written.yaml");
  EXPECT_EQ(back.camera_name, "webcam");
  EXPECT_EQ(back.width, 1280u);
  EXPECT_EQ(back.height, 720u);
  EXPECT_EQ(back.intrinsics, f.intrinsics);
  EXPECT_DOUBLE_EQ(back.projection[0], 1001.25) << "no projection given: written as K | 0";
  EXPECT_DOUBLE_EQ(back.projection[10], 1.0);
}

TEST(CameraFile, MissingKeyIsNamedWithWhereFilesComeFrom) {
  EXPECT_THAT(parse_error(replace(ros_text(), "image_height: 480\n", "")),
              AllOf(HasSubstr("cam.yaml"), HasSubstr("missing key 'image_height'"),
                    HasSubstr("groundeye calibrate intrinsics")));
}

TEST(CameraFile, UnknownKeyGetsASuggestion) {
  EXPECT_THAT(
      parse_error(replace(ros_text(), "distortion_coefficients:", "distortion_coeficients:")),
      AllOf(HasSubstr("cam.yaml:11:1: unknown key 'distortion_coeficients'"),
            HasSubstr("did you mean 'distortion_coefficients'?")));
}

TEST(CameraFile, WrongMatrixShapeIsNamed) {
  EXPECT_THAT(parse_error(replace(ros_text(), "0.000000]", "]")),
              HasSubstr("distortion_coefficients.data: expected a list of 5 numbers, found 4 "
                        "values"));
  EXPECT_THAT(parse_error(replace(ros_text(), "rows: 1", "rows: 2")),
              HasSubstr("distortion_coefficients.rows: 2 is not allowed: must be 1"));
}

TEST(CameraFile, NonFiniteOrTextValuesAreRefused) {
  EXPECT_THAT(parse_error(replace(ros_text(), "630.09955", ".nan")),
              HasSubstr("camera_matrix.data[0]: '.nan' is not a finite number"));
  EXPECT_THAT(parse_error(replace(ros_text(), "image_width: 640", "image_width: wide")),
              HasSubstr("image_width: 'wide' is not a finite number"));
}

TEST(CameraFile, SkewAndNonPositiveFocalLengthsAreRefused) {
  EXPECT_THAT(parse_error(replace(ros_text(), "630.09955,    0.     ", "630.09955,    2.5")),
              HasSubstr("camera_matrix: must have the form [fx, 0, cx, 0, fy, cy, 0, 0, 1] (no "
                        "skew)"));
  EXPECT_THAT(parse_error(replace(ros_text(), "630.09955", "-630")),
              HasSubstr("the focal lengths fx (data[0] = -630)"));
}

TEST(CameraFile, OnlyPlumbBobIsRead) {
  EXPECT_THAT(parse_error(read_text(kData / "fisheye_camera_info.yaml")),
              HasSubstr("cam.yaml:10:19: distortion_model: 'equidistant' is not supported"));
}

TEST(CameraFile, PrincipalPointOutsideTheImageIsRefused) {
  EXPECT_THAT(parse_error(replace(ros_text(), "image_width: 640", "image_width: 300")),
              HasSubstr("the principal point (318.42168, 237.89231) lies outside the 300 x 480 "
                        "image"));
}

TEST(CameraFile, MissingFileNamesThePath) {
  try {
    (void)read_camera_file("nowhere/camera.yaml");
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("nowhere/camera.yaml: cannot open the camera file"));
  }
}

TEST(CameraFile, ResolutionMismatchSaysWhatToDo) {
  CameraFile f;
  f.width = 1280;
  f.height = 720;
  EXPECT_FALSE(resolution_mismatch(f, "c.yaml", 1280, 720, "the camera").has_value());
  EXPECT_THAT(resolution_mismatch(f, "c.yaml", 640, 480, "the camera").value_or(""),
              HasSubstr("c.yaml: the camera file is for 1280 x 720 images, but the camera is 640 "
                        "x 480; intrinsics hold at one resolution only"));
}

// --- camera.calibration in a robot file -------------------------------------------------------

class RobotCalibrationKey : public ::testing::Test {
 protected:
  void SetUp() override {
    // One directory per test and process: ctest runs these tests in parallel, and a shared
    // directory let one test's TearDown delete the files another was reading.
    dir_ = std::filesystem::path(::testing::TempDir()) /
           ("ge_calibration_key_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    std::filesystem::create_directories(dir_ / "cameras");
    std::ofstream(dir_ / "cameras" / "cam.yaml") << ros_text();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write_robot(const std::string& camera) {
    const std::filesystem::path path = dir_ / "robot.yaml";
    std::ofstream(path) << "robot:\n  name: r\ncamera:\n  driver: mock\n" + camera +
                               "motors:\n  driver: mock\n";
    return path.string();
  }

  std::string error_of(const std::string& path) {
    try {
      (void)load_robot_config_file(path);
    } catch (const ConfigError& e) {
      return e.what();
    }
    ADD_FAILURE() << "expected a ConfigError";
    return {};
  }

  std::filesystem::path dir_;
};

TEST_F(RobotCalibrationKey, LoadsTheFileRelativeToTheRobotFile) {
  const RobotConfig c = load_robot_config_file(
      write_robot("  width: 640\n  height: 480\n  calibration: cameras/cam.yaml\n"));
  ASSERT_TRUE(c.camera.intrinsics.has_value());
  EXPECT_DOUBLE_EQ(c.camera.intrinsics->fx, 630.09955);
  EXPECT_DOUBLE_EQ(c.camera.intrinsics->distortion[1], -0.171708);
  EXPECT_EQ(c.camera.calibration, (dir_ / "cameras" / "cam.yaml").string());
}

TEST_F(RobotCalibrationKey, AResolutionMismatchIsAnError) {
  EXPECT_THAT(
      error_of(write_robot("  width: 1280\n  height: 720\n  calibration: cameras/cam.yaml\n")),
      AllOf(HasSubstr("robot.yaml:7:16: camera.calibration: "),
            HasSubstr("cam.yaml: the camera file is for 640 x 480 images, but "
                      "camera.width x camera.height is 1280 x 720")));
}

TEST_F(RobotCalibrationKey, InlineIntrinsicsAndAFileTogetherAreAnError) {
  EXPECT_THAT(error_of(write_robot("  width: 640\n  height: 480\n  calibration: cameras/cam.yaml\n"
                                   "  intrinsics: { fx: 500, fy: 500, cx: 320, cy: 240 }\n")),
              HasSubstr("camera.calibration: 'cameras/cam.yaml' and camera.intrinsics are both "
                        "given; keep one"));
}

TEST_F(RobotCalibrationKey, AMalformedOrMissingCameraFileNamesBothFiles) {
  std::ofstream(dir_ / "cameras" / "cam.yaml") << replace(ros_text(), "rows: 1", "rows: 3");
  EXPECT_THAT(
      error_of(write_robot("  width: 640\n  height: 480\n  calibration: cameras/cam.yaml\n")),
      AllOf(HasSubstr("robot.yaml:7:16: camera.calibration: "),
            HasSubstr("cam.yaml:12:9: distortion_coefficients.rows: 3 is not allowed")));
  EXPECT_THAT(
      error_of(write_robot("  width: 640\n  height: 480\n  calibration: cameras/no.yaml\n")),
      HasSubstr("no.yaml: cannot open the camera file"));
}

// --- Floor geometry ---------------------------------------------------------------------------

CameraIntrinsics intrinsics_of(const hal::sim::CameraModel& m) {
  return {m.fx, m.fy, m.cx, m.cy, m.distortion};
}

CameraMount mount_of(const hal::sim::CameraModel& m) {
  return {m.height_mm, m.pitch_deg, m.x_mm, m.y_mm, m.yaw_deg};
}

hal::sim::CameraModel pinhole_test_camera() {
  hal::sim::CameraModel m = test::test_camera();
  m.distortion = {};
  return m;
}

// The pixel hal/sim projects a floor point to (an implementation independent of ours).
cv::Point2f sim_pixel(const hal::sim::CameraModel& m, double x_mm, double y_mm) {
  const hal::sim::CameraPose pose = hal::sim::camera_pose(m, 0, 0, 0);
  double u = 0, v = 0;
  EXPECT_TRUE(
      hal::sim::project(m, pose, {static_cast<float>(x_mm), static_cast<float>(y_mm), 0}, u, v));
  return {static_cast<float>(u), static_cast<float>(v)};
}

cv::Mat to_mat(const Mat3& h) {
  return (cv::Mat_<double>(3, 3) << h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], h[8]);
}

const std::vector<cv::Point2f> kFloorQuad = {{600, 300}, {600, -300}, {1500, 500}, {1500, -500}};

TEST(FloorHomography, FromHeightAndPitchEqualsGetPerspectiveTransform) {
  const hal::sim::CameraModel cam = pinhole_test_camera();
  std::vector<cv::Point2f> pixels;
  for (const cv::Point2f& p : kFloorQuad) pixels.push_back(sim_pixel(cam, p.x, p.y));
  const cv::Mat reference = cv::getPerspectiveTransform(kFloorQuad, pixels);  // H[8] == 1
  const Mat3 h = floor_to_image_homography(intrinsics_of(cam), mount_of(cam));
  // Compare by what they do: pixels of floor points across the view agree within 0.02 px
  // (the reference goes through float pixels).
  std::vector<cv::Point2f> floor;
  for (double x = 400; x <= 3000; x += 200) {
    for (double y = -800; y <= 800; y += 200) floor.emplace_back(x, y);
  }
  std::vector<cv::Point2f> ours, theirs;
  cv::perspectiveTransform(floor, ours, to_mat(h));
  cv::perspectiveTransform(floor, theirs, reference);
  for (std::size_t i = 0; i < floor.size(); ++i) {
    EXPECT_NEAR(ours[i].x, theirs[i].x, 0.02) << floor[i];
    EXPECT_NEAR(ours[i].y, theirs[i].y, 0.02) << floor[i];
    const cv::Point2f sim = sim_pixel(cam, floor[i].x, floor[i].y);
    EXPECT_NEAR(ours[i].x, sim.x, 0.01) << floor[i];
    EXPECT_NEAR(ours[i].y, sim.y, 0.01) << floor[i];
  }
}

TEST(FloorHomography, WarpPerspectiveOfAFloorPictureMatchesTheReference) {
  const hal::sim::CameraModel cam = pinhole_test_camera();
  // A bird's-eye picture of the floor, 10 mm per pixel, x from 300 to 2300 mm (rows, far at the
  // top) and y from +800 to -800 mm (columns, left at the left): random tiles.
  constexpr double kMmPerPx = 10;
  const cv::Size size(160, 200);
  cv::Mat floor_img(size, CV_8U);
  std::mt19937 rng(5);
  for (int r = 0; r < size.height; ++r) {
    for (int c = 0; c < size.width; ++c) {
      floor_img.at<std::uint8_t>(r, c) =
          static_cast<std::uint8_t>(((r / 8 + c / 8) % 2) * 150 + static_cast<int>(rng() % 60));
    }
  }
  // Bird's-eye pixel (c, r) -> floor (x, y): x = 2300 - r s, y = 800 - c s.
  const cv::Mat s = (cv::Mat_<double>(3, 3) << 0, -kMmPerPx, 2300, -kMmPerPx, 0, 800, 0, 0, 1);
  std::vector<cv::Point2f> birds = {{20, 150}, {140, 150}, {30, 40}, {130, 60}}, pixels;
  for (const cv::Point2f& b : birds) {
    pixels.push_back(sim_pixel(cam, 2300 - b.y * kMmPerPx, 800 - b.x * kMmPerPx));
  }
  const cv::Mat reference = cv::getPerspectiveTransform(birds, pixels);
  const cv::Mat ours = to_mat(floor_to_image_homography(intrinsics_of(cam), mount_of(cam))) * s;
  const cv::Size view(static_cast<int>(cam.width), static_cast<int>(cam.height));
  cv::Mat a, b;
  cv::warpPerspective(floor_img, a, ours, view, cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
  cv::warpPerspective(floor_img, b, reference, view, cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  const double differing = cv::countNonZero(diff > 0) / static_cast<double>(diff.total());
  EXPECT_GT(cv::countNonZero(a), static_cast<int>(a.total() / 4)) << "the floor fills the view";
  EXPECT_LT(differing, 0.01) << "nearest-neighbour warps differ only where a pixel centre "
                                "falls on a tile edge";
}

TEST(MountFromHomography, RecoversTheMountExactly) {
  const hal::sim::CameraModel cam = pinhole_test_camera();
  const Mat3 h = floor_to_image_homography(intrinsics_of(cam), mount_of(cam));
  double ratio = 0;
  const auto e = mount_from_floor_homography(intrinsics_of(cam), h, &ratio);
  ASSERT_TRUE(e.has_value());
  EXPECT_NEAR(ratio, 1.0, 1e-9);
  EXPECT_NEAR(e->mount.height_mm, 320.0, 1e-6);
  EXPECT_NEAR(e->mount.pitch_deg, 24.0, 1e-9);
  EXPECT_NEAR(e->mount.yaw_deg, 2.0, 1e-9);
  EXPECT_NEAR(e->mount.x_mm, 60.0, 1e-6);
  EXPECT_NEAR(e->mount.y_mm, 15.0, 1e-6);
  EXPECT_NEAR(e->roll_deg, 0.0, 1e-9);
}

TEST(MountFromHomography, FourDistortedFloorPointsGiveHeightAndPitch) {
  // Lin et al. V.A: four measured floor points; the pixels carry the lens distortion and are
  // undistorted with the calibration first.
  hal::sim::CameraModel cam = test::test_camera();
  std::vector<cv::Point2d> pixels, undistorted;
  for (const cv::Point2f& p : kFloorQuad) pixels.emplace_back(sim_pixel(cam, p.x, p.y));
  const cv::Mat k = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  cv::undistortPoints(pixels, undistorted, k, cv::Mat(1, 5, CV_64F, cam.distortion.data()),
                      cv::noArray(), k);
  std::vector<cv::Point2f> dst(undistorted.begin(), undistorted.end());
  const cv::Mat h = cv::getPerspectiveTransform(kFloorQuad, dst);
  Mat3 hm{};
  for (int i = 0; i < 9; ++i) hm[static_cast<std::size_t>(i)] = h.at<double>(i);
  const auto e = mount_from_floor_homography(intrinsics_of(cam), hm, nullptr);
  ASSERT_TRUE(e.has_value());
  EXPECT_NEAR(e->mount.height_mm, 320.0, 1.0);
  EXPECT_NEAR(e->mount.pitch_deg, 24.0, 0.05);
  EXPECT_NEAR(e->mount.yaw_deg, 2.0, 0.05);
}

TEST(MountFromHomography, ASingularHomographyGivesNothing) {
  const CameraIntrinsics k = intrinsics_of(pinhole_test_camera());
  EXPECT_FALSE(mount_from_floor_homography(k, Mat3{1, 2, 3, 2, 4, 6, 1, 2, 3}, nullptr));
  EXPECT_FALSE(mount_from_floor_homography(k, Mat3{}, nullptr));
}

TEST(MountFromPose, ReadsRollPitchYawAndThePosition) {
  const CameraMount mount{250.0, 35.0, -20.0, 40.0, -12.0};
  const Mat3 r = mount_rotation(mount, 3.0);
  const Vec3d c{mount.x_mm, mount.y_mm, mount.height_mm};
  Vec3d t{};
  for (std::size_t i = 0; i < 3; ++i) {
    t[i] = -(r[i * 3] * c[0] + r[i * 3 + 1] * c[1] + r[i * 3 + 2] * c[2]);
  }
  const MountEstimate e = mount_from_pose(r, t);
  EXPECT_NEAR(e.roll_deg, 3.0, 1e-9);
  EXPECT_NEAR(e.mount.pitch_deg, 35.0, 1e-9);
  EXPECT_NEAR(e.mount.yaw_deg, -12.0, 1e-9);
  EXPECT_NEAR(e.mount.height_mm, 250.0, 1e-9);
  EXPECT_NEAR(e.mount.x_mm, -20.0, 1e-9);
  EXPECT_NEAR(e.mount.y_mm, 40.0, 1e-9);
}

// --- The renderer the calibration tests rely on ----------------------------------------------

TEST(ChessboardViews, CornersAreWhereTheCameraModelProjectsThem) {
  const hal::sim::CameraModel cam = test::test_camera();
  const test::Board board = test::view_board();
  const test::BoardPose pose = test::calibration_poses()[4];
  const test::GrayImage img = test::render_board(cam, board, pose);
  const cv::Mat gray(img.height, img.width, CV_8U, const_cast<std::uint8_t*>(img.pixels.data()));
  std::vector<cv::Point2f> corners;
  ASSERT_TRUE(cv::findChessboardCorners(gray, cv::Size(board.cols, board.rows), corners));
  cv::cornerSubPix(gray, corners, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
  // findChessboardCorners may start at either end of the board.
  double u0 = 0, v0 = 0;
  ASSERT_TRUE(test::project_corner(cam, board, pose, 0, 0, u0, v0));
  const bool reversed = std::hypot(corners.front().x - u0, corners.front().y - v0) > 5;
  double worst = 0;
  for (int r = 0; r < board.rows; ++r) {
    for (int c = 0; c < board.cols; ++c) {
      double u = 0, v = 0;
      ASSERT_TRUE(test::project_corner(cam, board, pose, c, r, u, v));
      const std::size_t i = static_cast<std::size_t>(r * board.cols + c);
      const cv::Point2f found = corners[reversed ? corners.size() - 1 - i : i];
      worst = std::max(worst, std::hypot(found.x - u, found.y - v));
    }
  }
  EXPECT_LT(worst, 0.15) << "px: the anti-aliased squares put the corners where they belong";
}

TEST(ChessboardViews, TheFloorBoardLiesOnTheFloorAhead) {
  const hal::sim::CameraModel cam = test::test_camera();
  const test::Board board = test::floor_board();
  const test::BoardPose pose =
      test::floor_board_pose(cam, test::kFloorBoardXmm, test::kFloorBoardYmm);
  double u = 0, v = 0, u1 = 0, v1 = 0, u2 = 0, v2 = 0;
  ASSERT_TRUE(test::project_corner(cam, board, pose, 0, 0, u, v));
  ASSERT_TRUE(test::project_corner(cam, board, pose, board.cols - 1, 0, u1, v1));
  ASSERT_TRUE(test::project_corner(cam, board, pose, 0, board.rows - 1, u2, v2));
  const cv::Point2f expected = sim_pixel(cam, test::kFloorBoardXmm, test::kFloorBoardYmm);
  EXPECT_NEAR(u, expected.x, 0.01);
  EXPECT_NEAR(v, expected.y, 0.01);
  EXPECT_GT(u1, u + 100) << "a row of corners runs to the robot's right";
  EXPECT_LT(v2, v - 30) << "the columns run away from the robot";
}

}  // namespace
}  // namespace ge::app
