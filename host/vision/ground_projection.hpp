#pragma once
// Projection of floor points into the image for a pinhole camera at a known height and
// attitude: HMMR eq. 1 (P_m = C R(theta, phi, psi) [r, -d sin(theta) - h, 0]^T), used to
// place the sonar echoes' obstacle base points in the image for the seed step (eq. 2).
//
// Frames: robot x forward, y left, z up, origin on the floor below the base centre. The
// camera sits at (x_mm, y_mm, height_mm) looking forward, pitched down by pitch (positive
// down) and rolled by roll (positive: the right side down). Image x right, y down.
// This is per-frame geometry on a handful of points, in double precision; the per-pixel
// work that uses its result (floor_seeds.hpp) is fixed point.

#include <cmath>
#include <optional>

#include "host/vision/floor_seeds.hpp"

namespace ge::vision {

struct CameraGeometry {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // at the resolution the points are wanted in
  double x_mm = 0, y_mm = 0, height_mm = 300;
  double pitch_rad = 0;  // mounting pitch plus the IMU's pitch
  double roll_rad = 0;   // the IMU's roll
  double yaw_rad = 0;    // mounting yaw, left positive
};

struct ImagePointF {
  double x = 0, y = 0;
};

// The pixel of the floor point (x_mm, y_mm) in the robot frame; nothing when the point is
// behind the camera or at/above the horizon.
[[nodiscard]] inline std::optional<ImagePointF> project_floor_point(const CameraGeometry& g,
                                                                    double x_mm,
                                                                    double y_mm) noexcept {
  // Into the camera's level frame: forward f, left l, up u (the floor is at u = -height).
  const double dx = x_mm - g.x_mm, dy = y_mm - g.y_mm;
  const double cyaw = std::cos(g.yaw_rad), syaw = std::sin(g.yaw_rad);
  const double f = cyaw * dx + syaw * dy;
  const double l = -syaw * dx + cyaw * dy;
  const double u = -g.height_mm;
  // Pitch down by p: the optical axis z = f cos p - u sin p; the image "down" axis
  // yd = f sin p + ... written out for a right-handed camera frame (x right, y down, z out).
  const double cp = std::cos(g.pitch_rad), sp = std::sin(g.pitch_rad);
  const double zc = f * cp - u * sp;
  const double yc_level = -(u * cp + f * sp);  // down in the pitched camera
  const double xc_level = -l;                  // right
  // Roll about the optical axis.
  const double cr = std::cos(g.roll_rad), sr = std::sin(g.roll_rad);
  const double xc = cr * xc_level - sr * yc_level;
  const double yc = sr * xc_level + cr * yc_level;
  if (zc <= 1e-6) return std::nullopt;
  const ImagePointF p{g.fx * xc / zc + g.cx, g.fy * yc / zc + g.cy};
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return std::nullopt;
  return p;
}

[[nodiscard]] inline ImagePointQ4 to_q4(const ImagePointF& p) noexcept {
  return ImagePointQ4{static_cast<std::int32_t>(std::lround(p.x * 16.0)),
                      static_cast<std::int32_t>(std::lround(p.y * 16.0))};
}

}  // namespace ge::vision
