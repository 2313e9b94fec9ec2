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
//
// Lens distortion: the frames are not undistorted (no remap on the per-frame path), so the
// geometry carries the calibration's plumb_bob coefficients and applies them here, on the
// normalised image coordinates (x/z, y/z), as OpenCV's projectPoints does:
//   r^2 = x^2 + y^2, radial = 1 + k1 r^2 + k2 r^4 + k3 r^6,
//   x_d = x radial + 2 p1 x y + p2 (r^2 + 2 x^2),  y_d = y radial + p1 (r^2 + 2 y^2) + 2 p2 x y.
// The coefficients are resolution-free (normalised coordinates), so the working geometry
// uses the capture resolution's unchanged.

#include <array>
#include <cmath>
#include <optional>

#include "host/vision/floor_seeds.hpp"

namespace ge::vision {

struct CameraGeometry {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // at the resolution the points are wanted in
  double x_mm = 0, y_mm = 0, height_mm = 300;
  double pitch_rad = 0;                // mounting pitch plus the IMU's pitch
  double roll_rad = 0;                 // the IMU's roll
  double yaw_rad = 0;                  // mounting yaw, left positive
  std::array<double, 5> distortion{};  // plumb_bob k1 k2 p1 p2 k3 (OpenCV order); 0: pinhole
};

struct ImagePointF {
  double x = 0, y = 0;
};

// Normalised undistorted -> distorted coordinates (the model above).
[[nodiscard]] inline ImagePointF distort_normalised(const CameraGeometry& g, double x,
                                                    double y) noexcept {
  const auto& d = g.distortion;
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  return {x * radial + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x),
          y * radial + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y};
}

// Whether the radial model still grows with the radius at r^2 (d(r radial)/dr > 0): beyond
// the first radius where it stops, the polynomial folds back and a point outside the field
// of view would land inside the image, so such points have no image.
[[nodiscard]] inline bool distortion_unfolded_at(const CameraGeometry& g, double r2) noexcept {
  const auto& d = g.distortion;
  return 1 + r2 * (3 * d[0] + r2 * (5 * d[1] + r2 * 7 * d[4])) > 0;
}

// The inverse of distort_normalised by fixed-point iteration, as cv::undistortPoints does;
// it stops when a step moves the point by less than 1e-12 (at most 50 steps).
[[nodiscard]] inline ImagePointF undistort_normalised(const CameraGeometry& g, double xd,
                                                      double yd) noexcept {
  const auto& d = g.distortion;
  double x = xd, y = yd;
  for (int i = 0; i < 50; ++i) {
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
    const double dx = 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x);
    const double dy = d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y;
    const double nx = (xd - dx) / radial, ny = (yd - dy) / radial;
    const bool done = std::abs(nx - x) + std::abs(ny - y) < 1e-12;
    x = nx;
    y = ny;
    if (done) break;
  }
  return {x, y};
}

// The pixel of the point (x_mm, y_mm, z_mm) in the robot frame (z up from the floor);
// nothing when the point is behind the camera or beyond the distortion model's fold.
[[nodiscard]] inline std::optional<ImagePointF> project_point(const CameraGeometry& g, double x_mm,
                                                              double y_mm, double z_mm) noexcept {
  // Into the camera's level frame: forward f, left l, up u (the floor is at u = -height).
  const double dx = x_mm - g.x_mm, dy = y_mm - g.y_mm;
  const double cyaw = std::cos(g.yaw_rad), syaw = std::sin(g.yaw_rad);
  const double f = cyaw * dx + syaw * dy;
  const double l = -syaw * dx + cyaw * dy;
  const double u = z_mm - g.height_mm;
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
  const double xn = xc / zc, yn = yc / zc;
  if (!distortion_unfolded_at(g, xn * xn + yn * yn)) return std::nullopt;
  const ImagePointF n = distort_normalised(g, xn, yn);
  const ImagePointF p{g.fx * n.x + g.cx, g.fy * n.y + g.cy};
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return std::nullopt;
  return p;
}

// The pixel of the floor point (x_mm, y_mm) in the robot frame; nothing when the point is
// behind the camera, at/above the horizon, or beyond the distortion model's fold.
[[nodiscard]] inline std::optional<ImagePointF> project_floor_point(const CameraGeometry& g,
                                                                    double x_mm,
                                                                    double y_mm) noexcept {
  return project_point(g, x_mm, y_mm, 0.0);
}

[[nodiscard]] inline ImagePointQ4 to_q4(const ImagePointF& p) noexcept {
  return ImagePointQ4{static_cast<std::int32_t>(std::lround(p.x * 16.0)),
                      static_cast<std::int32_t>(std::lround(p.y * 16.0))};
}

}  // namespace ge::vision
