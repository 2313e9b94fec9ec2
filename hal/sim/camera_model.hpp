#pragma once
// The simulated camera's geometry: pinhole intrinsics with plumb_bob distortion (the robot
// file's camera.intrinsics, OpenCV's model and coefficient order), mounted on the robot at
// camera.mount (height, pitch down positive, offsets, yaw). OpenCV camera frame: x right,
// y down, z along the optical axis; a pixel's coordinate is its centre (OpenCV convention).

#include <array>
#include <cstdint>

#include "hal/sim/scene.hpp"

namespace ge::hal::sim {

struct CameraModel {
  std::uint32_t width = 320;
  std::uint32_t height = 240;
  double fx = 277.0;  // pixels
  double fy = 277.0;
  double cx = 159.5;
  double cy = 119.5;
  std::array<double, 5> distortion{};  // k1 k2 p1 p2 k3
  double height_mm = 300.0;            // optical centre above the floor
  double pitch_deg = 20.0;             // below the horizon
  double x_mm = 0.0;                   // ahead of the base centre
  double y_mm = 0.0;                   // left of the base centre
  double yaw_deg = 0.0;                // left positive
};

// An ideal pinhole with the given horizontal field of view and centred principal point:
// what the simulator uses when the robot file has no calibration.
[[nodiscard]] CameraModel pinhole_for_fov(std::uint32_t width, std::uint32_t height,
                                          double hfov_deg);

// The camera's optical centre and axes in the world frame for a robot pose.
struct CameraPose {
  Vec3 origin;
  Vec3 forward;  // optical axis (camera z)
  Vec3 right;    // camera x
  Vec3 down;     // camera y
};
[[nodiscard]] CameraPose camera_pose(const CameraModel& m, double robot_x_mm, double robot_y_mm,
                                     double robot_yaw_rad) noexcept;

// Normalised undistorted coordinates -> distorted (plumb_bob), and the inverse by fixed-point
// iteration (as cv::undistortPoints does).
void distort(const CameraModel& m, double xn, double yn, double& xd, double& yd) noexcept;
void undistort(const CameraModel& m, double xd, double yd, double& xn, double& yn) noexcept;

// World point -> pixel coordinates (with distortion). False when behind the camera.
[[nodiscard]] bool project(const CameraModel& m, const CameraPose& pose, Vec3 world_mm, double& u,
                           double& v) noexcept;

}  // namespace ge::hal::sim
