// Writes the pictures the `groundeye calibrate` CLI tests run on, rendered through the
// simulator's camera model with known intrinsics, distortion and mount (chessboard_views.hpp):
//   DIR/views/view1..8.png   the board tilted in eight ways (calibrate intrinsics)
//   DIR/degenerate/d1..3.png the board squarely facing the camera (a degenerate set)
//   DIR/blank/blank1..3.png  no board at all
//   DIR/floor.png            the 40 mm board lying on the floor ahead of the robot
//   DIR/floor_turned.png     the board turned a quarter turn on the floor
//   DIR/floor_small.png      the same at 320 x 240 (a resolution mismatch)
//   DIR/robot.yaml           a 640 x 480 robot file whose camera.mount calibrate updates
// Usage: ge_make_calibration_views DIR

#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/app/chessboard_views.hpp"

namespace {

bool write(const ge::test::GrayImage& img, const std::filesystem::path& path) {
  if (ge::test::write_png(img, path.string().c_str())) return true;
  std::fprintf(stderr, "ge_make_calibration_views: cannot write %s\n", path.string().c_str());
  return false;
}

// "<stem><n>.png", appended piece by piece: GCC 12 at -O3 reports a false -Wrestrict on
// `"literal" + std::string&&` (GCC bug 105329), which breaks the release build under -Werror.
std::string numbered_png(const char* stem, std::size_t n) {
  std::string name = stem;
  name += std::to_string(n);
  name += ".png";
  return name;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: ge_make_calibration_views DIR\n");
    return 2;
  }
  namespace fs = std::filesystem;
  using namespace ge::test;
  const fs::path dir = argv[1];
  for (const char* sub : {"views", "degenerate", "blank"}) fs::create_directories(dir / sub);

  const ge::hal::sim::CameraModel camera = test_camera();
  RenderOptions noisy;
  noisy.noise_sigma = 2.0;
  bool ok = true;
  const auto poses = calibration_poses();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    noisy.seed = static_cast<std::uint32_t>(i + 1);
    ok &= write(render_board(camera, view_board(), poses[i], noisy),
                dir / "views" / numbered_png("view", i + 1));
  }
  const auto flat = degenerate_poses();
  for (std::size_t i = 0; i < flat.size(); ++i) {
    ok &= write(render_board(camera, view_board(), flat[i]),
                dir / "degenerate" / numbered_png("d", i + 1));
  }
  // No board at all: the plain background.
  GrayImage blank;
  blank.width = static_cast<int>(camera.width);
  blank.height = static_cast<int>(camera.height);
  blank.pixels.assign(static_cast<std::size_t>(blank.width * blank.height), 110);
  for (int i = 1; i <= 3; ++i) {
    ok &= write(blank, dir / "blank" / numbered_png("blank", static_cast<std::size_t>(i)));
  }
  const BoardPose floor = floor_board_pose(camera, kFloorBoardXmm, kFloorBoardYmm);
  ok &= write(render_board(camera, floor_board(), floor, noisy), dir / "floor.png");
  const BoardPose turned = floor_board_pose(camera, kFloorBoardXmm, kFloorBoardYmm, true);
  ok &= write(render_board(camera, floor_board(), turned, noisy), dir / "floor_turned.png");
  ge::hal::sim::CameraModel small = camera;
  small.width = 320;
  small.height = 240;
  small.fx /= 2;
  small.fy /= 2;
  small.cx /= 2;
  small.cy /= 2;
  ok &= write(render_board(small, floor_board(), floor), dir / "floor_small.png");

  std::ofstream robot(dir / "robot.yaml");
  robot << "robot:\n  name: calib-test\ncamera:\n  driver: mock\n  width: 640\n  height: 480\n"
           "  mount:\n    height_mm: 300          # lens above the floor\n"
           "    pitch_deg: 20           # down positive\nmotors:\n  driver: mock\n";
  ok &= static_cast<bool>(robot.flush());
  std::printf("ge_make_calibration_views: wrote the calibration pictures into %s\n",
              dir.string().c_str());
  return ok ? 0 : 1;
}
