#pragma once
// Semi-autonomous mode, HMMR eq. 8: the joystick (j_x, j_y) becomes a goal in the world
// frame, I_P_G = R_z(psi) s [j_x j_y 0]^T + I_P_R, with s the scale from the robot file.
// j_x is along the robot's x (stick forward = ahead), j_y along its y (stick left = left).
// Inside the dead band (both axes) the stick is released: no goal, the robot stops.

#include <cmath>
#include <optional>

#include "host/nav/nav_types.hpp"

namespace ge::nav {

[[nodiscard]] inline std::optional<Pose> joystick_goal(const Pose& robot, double jx, double jy,
                                                       double scale_mm, double deadband) noexcept {
  if (std::fabs(jx) <= deadband && std::fabs(jy) <= deadband) return std::nullopt;
  jx = std::fmax(-1.0, std::fmin(1.0, jx));
  jy = std::fmax(-1.0, std::fmin(1.0, jy));
  const double c = std::cos(robot.yaw_rad), s = std::sin(robot.yaw_rad);
  Pose g;
  g.x_mm = robot.x_mm + scale_mm * (c * jx - s * jy);
  g.y_mm = robot.y_mm + scale_mm * (s * jx + c * jy);
  g.yaw_rad = wrap_angle(robot.yaw_rad + std::atan2(jy, jx));
  return g;
}

}  // namespace ge::nav
