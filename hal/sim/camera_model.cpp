#include "hal/sim/camera_model.hpp"

#include <cmath>

namespace ge::hal::sim {

CameraModel pinhole_for_fov(std::uint32_t width, std::uint32_t height, double hfov_deg) {
  CameraModel m;
  m.width = width;
  m.height = height;
  m.fx = m.fy = (width / 2.0) / std::tan(hfov_deg * 3.14159265358979 / 360.0);
  m.cx = (width - 1) / 2.0;
  m.cy = (height - 1) / 2.0;
  return m;
}

CameraPose camera_pose(const CameraModel& m, double robot_x_mm, double robot_y_mm,
                       double robot_yaw_rad) noexcept {
  const double c = std::cos(robot_yaw_rad), s = std::sin(robot_yaw_rad);
  const double yaw = robot_yaw_rad + m.yaw_deg * 3.14159265358979 / 180.0;
  const double pitch = m.pitch_deg * 3.14159265358979 / 180.0;
  const double cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch), sp = std::sin(pitch);
  CameraPose p;
  p.origin = {static_cast<float>(robot_x_mm + c * m.x_mm - s * m.y_mm),
              static_cast<float>(robot_y_mm + s * m.x_mm + c * m.y_mm),
              static_cast<float>(m.height_mm)};
  // Forward pitched down by R_y(pitch) about the robot's left axis, then yawed; right is
  // unaffected by pitch; down completes the right-handed camera frame (right x down = forward).
  p.forward = {static_cast<float>(cp * cy), static_cast<float>(cp * sy), static_cast<float>(-sp)};
  p.right = {static_cast<float>(sy), static_cast<float>(-cy), 0.0f};
  p.down = {static_cast<float>(-sp * cy), static_cast<float>(-sp * sy), static_cast<float>(-cp)};
  return p;
}

void distort(const CameraModel& m, double x, double y, double& xd, double& yd) noexcept {
  const auto& d = m.distortion;
  const double r2 = x * x + y * y;
  const double radial = 1 + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
  xd = x * radial + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x);
  yd = y * radial + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y;
}

void undistort(const CameraModel& m, double xd, double yd, double& xn, double& yn) noexcept {
  const auto& d = m.distortion;
  double x = xd, y = yd;
  for (int i = 0; i < 30; ++i) {
    const double r2 = x * x + y * y;
    const double radial = 1 + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
    const double dx = 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x);
    const double dy = d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y;
    x = (xd - dx) / radial;
    y = (yd - dy) / radial;
  }
  xn = x;
  yn = y;
}

bool project(const CameraModel& m, const CameraPose& pose, Vec3 p, double& u, double& v) noexcept {
  const Vec3 d = p - pose.origin;
  const double zc = dot(d, pose.forward);
  if (zc <= 1e-6) return false;
  double xd = 0, yd = 0;
  distort(m, dot(d, pose.right) / zc, dot(d, pose.down) / zc, xd, yd);
  u = m.fx * xd + m.cx;
  v = m.fy * yd + m.cy;
  return true;
}

}  // namespace ge::hal::sim
