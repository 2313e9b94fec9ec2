#pragma once
// The inverse of vision::project_floor_point (HMMR eq. 1; eqs. 9-10 "the projection from a
// 2D point on the image to a 3D point on the ground plane ... using the inverse function of
// (9)"): the floor point in the robot frame whose image is pixel (u, v). Start-up geometry
// (lookup tables are built from it), in double precision.

#include <cmath>
#include <optional>

#include "host/vision/ground_projection.hpp"

namespace ge::mapping {

struct FloorPointF {
  double x_mm = 0, y_mm = 0;
};

// Nothing when the pixel's ray does not reach the floor (at or above the horizon).
[[nodiscard]] inline std::optional<FloorPointF> pixel_to_floor(const vision::CameraGeometry& g,
                                                               double u, double v) noexcept {
  if (g.fx == 0 || g.fy == 0) return std::nullopt;
  // Ray in the camera frame (x right, y down, z along the optical axis), the lens
  // distortion undone (ground_projection.hpp).
  const vision::ImagePointF n =
      vision::undistort_normalised(g, (u - g.cx) / g.fx, (v - g.cy) / g.fy);
  const double xc = n.x, yc = n.y, zc = 1.0;
  // Undo the roll (project_floor_point rotates the level frame by +roll).
  const double cr = std::cos(g.roll_rad), sr = std::sin(g.roll_rad);
  const double x_level = cr * xc + sr * yc;
  const double y_level = -sr * xc + cr * yc;
  // Undo the pitch: zc = f cos p - u sin p, y_level = -(u cos p + f sin p), x_level = -l.
  const double cp = std::cos(g.pitch_rad), sp = std::sin(g.pitch_rad);
  const double f = zc * cp - y_level * sp;
  const double up = -zc * sp - y_level * cp;
  const double l = -x_level;
  if (up >= -1e-9) return std::nullopt;  // parallel to or rising above the floor
  const double t = -g.height_mm / up;
  const double fw = t * f, lw = t * l;
  // Undo the mounting yaw and offset.
  const double cy = std::cos(g.yaw_rad), sy = std::sin(g.yaw_rad);
  const FloorPointF p{g.x_mm + cy * fw - sy * lw, g.y_mm + sy * fw + cy * lw};
  if (!std::isfinite(p.x_mm) || !std::isfinite(p.y_mm)) return std::nullopt;
  return p;
}

}  // namespace ge::mapping
