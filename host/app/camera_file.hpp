#pragma once
// Camera files: the ROS camera_info YAML layout (camera_calibration_parsers), so a file
// written by `groundeye calibrate intrinsics` and one written by ROS's camera_calibration
// load alike:
//
//   image_width: 640
//   image_height: 480
//   camera_name: webcam
//   camera_matrix: {rows: 3, cols: 3, data: [fx, 0, cx, 0, fy, cy, 0, 0, 1]}
//   distortion_model: plumb_bob
//   distortion_coefficients: {rows: 1, cols: 5, data: [k1, k2, p1, p2, k3]}
//   rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}
//   projection_matrix: {rows: 3, cols: 4, data: [fx', 0, cx', 0, 0, fy', cy', 0, 0, 0, 1, 0]}
//
// and the floor geometry a calibrated camera and its mount define: the ground homography
// (Gittoes & Green III.A; HMMR eqs. 9-10 with the floor at z = 0) and the way back from a
// measured pose or homography to the mount (height, pitch, roll, yaw; Lin et al. V.A).
// Start-up and tools only: these functions allocate and throw.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "host/app/robot_config.hpp"

namespace ge::app {

struct CameraFile {
  std::string camera_name;
  std::uint32_t width = 0;  // image_width, pixels
  std::uint32_t height = 0;
  CameraIntrinsics intrinsics;  // from camera_matrix and distortion_coefficients
  std::array<double, 9> rectification{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major 3x3
  std::array<double, 12> projection{};  // row-major 3x4; zero: written as K | 0
};

// Parses a camera file. Throws ConfigError naming source, the key and what to do (missing or
// unknown key, wrong shape, a distortion model other than plumb_bob, skew, non-finite or
// out-of-range values).
[[nodiscard]] CameraFile parse_camera_file(std::string_view yaml, std::string_view source);
[[nodiscard]] CameraFile read_camera_file(const std::string& path);

// The file's text (numbers with 12 significant digits), and writing it; write_camera_file
// throws std::runtime_error naming the path when it cannot.
[[nodiscard]] std::string camera_file_text(const CameraFile& file);
void write_camera_file(const std::string& path, const CameraFile& file);

// "camera.yaml: the camera file is for 1280 x 720 images, but <what>: is 640 x 480; ..."
// when the resolutions differ, nothing otherwise.
[[nodiscard]] std::optional<std::string> resolution_mismatch(const CameraFile& file,
                                                             std::string_view source,
                                                             std::uint32_t width,
                                                             std::uint32_t height,
                                                             std::string_view what);

// --- Floor geometry ----------------------------------------------------------------------------

using Mat3 = std::array<double, 9>;  // row-major
using Vec3d = std::array<double, 3>;

// The homography from the floor (robot frame x, y in mm, z = 0) to undistorted pixels of a
// camera at `mount` (no roll): s [u v 1]^T = H [x y 1]^T, scaled so H[8] == 1 when the
// robot origin is not on the horizon. HMMR eqs. 9-10 with z_A = 0.
[[nodiscard]] Mat3 floor_to_image_homography(const CameraIntrinsics& k, const CameraMount& mount);

// The robot-frame -> camera-frame rotation (rows: camera x right, y down, z forward in robot
// coordinates) of a camera at `mount` rolled by roll_deg (right side down positive).
[[nodiscard]] Mat3 mount_rotation(const CameraMount& mount, double roll_deg);

// A camera's placement on the robot as measured by calibrate ground.
struct MountEstimate {
  CameraMount mount;      // height, pitch (down positive), yaw (left positive), x, y
  double roll_deg = 0.0;  // right side down positive; the robot file assumes 0
};

// From a pose that maps robot-frame points to camera-frame points, p_c = R p + t (what
// cv::solvePnP returns for floor points given in the robot frame).
[[nodiscard]] MountEstimate mount_from_pose(const Mat3& r, const Vec3d& t);

// From a floor -> undistorted-pixel homography and the intrinsics (Lin et al. V.A: the IPT
// homography from four measured floor points): K^-1 H = lambda [r1 r2 t]. Nothing when H is
// degenerate (singular, or the camera would be below the floor). column_ratio receives
// |r1| / |r2| before normalisation: near 1 when H and K agree (a check on the points).
[[nodiscard]] std::optional<MountEstimate> mount_from_floor_homography(const CameraIntrinsics& k,
                                                                       const Mat3& h,
                                                                       double* column_ratio);

}  // namespace ge::app
