// Lens distortion in the start-up geometry (vision/ground_projection.hpp,
// mapping/floor_backprojection.hpp): the frames are not undistorted, so a floor point's pixel
// must be where the lens puts it. The reference is the simulator's camera model
// (hal/sim/camera_model.cpp), written separately and used to render the simulated frames.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

#include "hal/sim/camera_model.hpp"
#include "host/mapping/floor_backprojection.hpp"
#include "host/vision/ground_projection.hpp"

namespace ge::mapping {
namespace {

namespace sim = hal::sim;

// The tracked-webcam example's calibration (host/app/robots/tracked-webcam-example.yaml)
// and a strong barrel lens of a wide-angle webcam.
constexpr std::array<double, 5> kExampleLens{0.092, -0.204, 0.0011, -0.0007, 0.081};
constexpr std::array<double, 5> kBarrelLens{-0.30, 0.09, 0.0012, -0.0008, 0.0};

sim::CameraModel model(const std::array<double, 5>& lens) {
  sim::CameraModel m = sim::pinhole_for_fov(320, 240, 70.0);
  m.cx = 161.3;  // off centre, as calibrations are
  m.cy = 117.8;
  m.distortion = lens;
  m.height_mm = 300;
  m.pitch_deg = 20;
  return m;
}

vision::CameraGeometry geometry(const sim::CameraModel& m) {
  vision::CameraGeometry g;
  g.fx = m.fx;
  g.fy = m.fy;
  g.cx = m.cx;
  g.cy = m.cy;
  g.x_mm = m.x_mm;
  g.y_mm = m.y_mm;
  g.height_mm = m.height_mm;
  g.pitch_rad = m.pitch_deg * std::numbers::pi / 180.0;
  g.yaw_rad = m.yaw_deg * std::numbers::pi / 180.0;
  g.distortion = m.distortion;
  return g;
}

bool inside(const sim::CameraModel& m, double u, double v) {
  return u >= -0.5 && v >= -0.5 && u < m.width - 0.5 && v < m.height - 0.5;
}

// Every floor point in view on a 50 mm grid: the pixel is the simulator's, and the pinhole
// model alone would be off by pixels toward the image corners (what the fix is for).
void expect_pixels_match_the_simulator(const std::array<double, 5>& lens, double pinhole_off_px) {
  const sim::CameraModel m = model(lens);
  const vision::CameraGeometry g = geometry(m);
  vision::CameraGeometry pinhole = g;
  pinhole.distortion = {};
  const sim::CameraPose pose = sim::camera_pose(m, 0, 0, 0);
  int compared = 0;
  double worst_pinhole = 0;
  for (double x = 300; x <= 4000; x += 50) {
    for (double y = -3000; y <= 3000; y += 50) {
      double u = 0, v = 0;
      if (!sim::project(m, pose, sim::Vec3{static_cast<float>(x), static_cast<float>(y), 0.0f}, u,
                        v) ||
          !inside(m, u, v)) {
        continue;
      }
      const auto p = vision::project_floor_point(g, x, y);
      ASSERT_TRUE(p.has_value()) << x << ", " << y;
      // The simulator's pose is in float: 0.02 px covers its rounding at 4 m.
      EXPECT_NEAR(p->x, u, 0.02) << x << ", " << y;
      EXPECT_NEAR(p->y, v, 0.02) << x << ", " << y;
      const auto q = vision::project_floor_point(pinhole, x, y);
      ASSERT_TRUE(q.has_value());
      worst_pinhole = std::max(worst_pinhole, std::hypot(q->x - u, q->y - v));
      ++compared;
    }
  }
  EXPECT_GT(compared, 500);
  EXPECT_GT(worst_pinhole, pinhole_off_px);
}

TEST(LensDistortion, AFloorPointsPixelIsWhereTheSimulatorsLensPutsIt) {
  expect_pixels_match_the_simulator(kExampleLens, 1.0);
  expect_pixels_match_the_simulator(kBarrelLens, 5.0);
}

// pixel_to_floor undoes project_floor_point for every pixel below the horizon, out to the
// image corners, and agrees with the simulator's own inverse (sim::undistort).
TEST(LensDistortion, APixelsFloorPointProjectsBackToThePixel) {
  for (const auto& lens : {kExampleLens, kBarrelLens}) {
    const sim::CameraModel m = model(lens);
    const vision::CameraGeometry g = geometry(m);
    int compared = 0;
    for (double v = 0; v < 240; v += 7) {
      for (double u = 0; u < 320; u += 7) {
        const auto f = pixel_to_floor(g, u, v);
        double xn = 0, yn = 0;
        sim::undistort(m, (u - m.cx) / m.fx, (v - m.cy) / m.fy, xn, yn);
        const vision::ImagePointF n =
            vision::undistort_normalised(g, (u - g.cx) / g.fx, (v - g.cy) / g.fy);
        EXPECT_NEAR(n.x, xn, 1e-9);
        EXPECT_NEAR(n.y, yn, 1e-9);
        if (!f) continue;  // at or above the horizon
        const auto p = vision::project_floor_point(g, f->x_mm, f->y_mm);
        ASSERT_TRUE(p.has_value()) << u << ", " << v;
        EXPECT_NEAR(p->x, u, 1e-6);
        EXPECT_NEAR(p->y, v, 1e-6);
        ++compared;
      }
    }
    EXPECT_GT(compared, 800);
  }
}

// A strong barrel polynomial turns back beyond some radius (r_d = r (1 + k1 r^2) peaks at
// r^2 = -1 / (3 k1)); a point past it would land back inside the image, so it has none.
TEST(LensDistortion, APointBeyondTheLensModelsFoldHasNoImage) {
  sim::CameraModel m = model({-0.5, 0, 0, 0, 0});  // folds at r^2 = 2/3, 39 degrees off axis
  m.pitch_deg = 0;
  const vision::CameraGeometry g = geometry(m);
  // 1000 mm ahead, 1000 mm to the side: 45 degrees off axis, r^2 = 1.09 with the height.
  const double x = 1000, y = -1000;
  const double xn = 1000.0 / 1000.0, yn = 300.0 / 1000.0;
  const vision::ImagePointF folded = vision::distort_normalised(g, xn, yn);
  EXPECT_TRUE(inside(m, g.fx * folded.x + g.cx, g.fy * folded.y + g.cy))
      << "the polynomial alone would put it in the image";
  EXPECT_FALSE(vision::project_floor_point(g, x, y).has_value());
  // Inside the fold the point has its image.
  EXPECT_TRUE(vision::project_floor_point(g, 1000, -300).has_value());
}

}  // namespace
}  // namespace ge::mapping
