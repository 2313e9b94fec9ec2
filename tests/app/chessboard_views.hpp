#pragma once
// Renders chessboard pictures through the simulator's camera model (hal/sim/camera_model.hpp:
// pinhole + plumb_bob), for the calibration tests: every pixel is cast back through the lens
// (undistort -> ray) onto the board's plane, so the known intrinsics, distortion and pose are
// what a correct calibration must recover. Squares are anti-aliased with an exact box filter
// of each pixel's footprint on the board; noise is optional.

#include <array>
#include <cstdint>
#include <vector>

#include "hal/sim/camera_model.hpp"

namespace ge::test {

struct Board {
  int cols = 9;  // inner corners across (OpenCV pattern width)
  int rows = 6;  // inner corners down
  double square_mm = 25.0;
  double margin_squares = 1.0;  // white border around the squares, in squares
};

// A board pose in the camera frame (x right, y down, z forward): p_camera = R p_board + t,
// R row-major. Board frame: origin at the first inner corner, x along a row (cols), y down
// the columns (rows), z = x cross y.
struct BoardPose {
  std::array<double, 9> r{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::array<double, 3> t_mm{};
};

// A board whose centre sits at centre_mm (camera frame), turned by rx, ry, rz degrees about
// the camera's x, y and z axes (applied in that order).
[[nodiscard]] BoardPose tilted_pose(const Board& board, double rx_deg, double ry_deg, double rz_deg,
                                    std::array<double, 3> centre_mm);

struct RenderOptions {
  std::uint8_t black = 30;
  std::uint8_t white = 225;
  std::uint8_t background = 110;
  double noise_sigma = 0.0;  // Gaussian, grey levels
  std::uint32_t seed = 1;
};

// An 8-bit grey image, row-major, width x height of the model.
struct GrayImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;
};

[[nodiscard]] GrayImage render_board(const hal::sim::CameraModel& camera, const Board& board,
                                     const BoardPose& pose, const RenderOptions& options = {});

// The pose of a board lying on the floor as calibrate ground expects it: its inner corner
// nearest the robot on the left at (x_mm, y_mm) in the robot frame, rows of corners running
// to the robot's right and columns away from it, seen by `camera` at its mount. turned: the
// board turned a quarter turn (rows of corners running away from the robot, columns to its
// right), which calibrate ground must handle alike.
[[nodiscard]] BoardPose floor_board_pose(const hal::sim::CameraModel& camera, double x_mm,
                                         double y_mm, bool turned = false);

// Where the board's inner corner (col, row) appears (with distortion), for checks.
[[nodiscard]] bool project_corner(const hal::sim::CameraModel& camera, const Board& board,
                                  const BoardPose& pose, int col, int row, double& u, double& v);

// Writes the image as PNG (the tests' fixture uses it); false on failure.
[[nodiscard]] bool write_png(const GrayImage& image, const char* path);

// The camera the calibration tests recover: 640 x 480, fx 520, fy 522, cx 322, cy 238,
// barrel distortion k1 -0.28, k2 0.09, p1 0.0008, p2 -0.0005, k3 0; mounted 320 mm high,
// pitched 24 degrees down, yawed 2 degrees left, 60 mm ahead of and 15 mm left of the base
// centre.
[[nodiscard]] hal::sim::CameraModel test_camera();

// The chessboard the views show (9x6 inner corners, 25 mm squares) and the one on the floor
// (9x6, 40 mm squares, nearest-left inner corner 450 mm ahead and 160 mm left of the base
// centre).
[[nodiscard]] Board view_board();
[[nodiscard]] Board floor_board();
inline constexpr double kFloorBoardXmm = 450.0;
inline constexpr double kFloorBoardYmm = 160.0;

// Eight views that constrain every intrinsic: the board tilted 20 to 35 degrees about
// different axes and placed across the image.
[[nodiscard]] std::vector<BoardPose> calibration_poses();

// Three views of the board squarely facing the camera at different distances: they cannot
// separate the focal length from the distance (Zhang's degenerate case).
[[nodiscard]] std::vector<BoardPose> degenerate_poses();

}  // namespace ge::test
