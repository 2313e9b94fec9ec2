// The renderer against the analytic pinhole projection, worked out in analytic() below
// independently of hal/sim/camera_model (robot at the origin looking along +x).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "hal/sim/camera_model.hpp"
#include "hal/sim/renderer.hpp"
#include "hal/sim/scene.hpp"
#include "hal/sim/world.hpp"
#include "tests/sim/sim_test_support.hpp"

namespace ge::hal::sim {
namespace {

struct Frame {
  std::vector<std::uint8_t> yuyv, labels;
  std::vector<std::uint16_t> depth;
  RenderStats stats;
};

Frame render(const World& w, const CameraModel& cam, double x = 0, double y = 0, double yaw = 0) {
  const Scene scene(w);
  Renderer r(cam, scene, w.seed, w.camera);
  Frame f;
  const std::size_t n = static_cast<std::size_t>(cam.width) * cam.height;
  f.yuyv.resize(n * 2);
  f.labels.resize(n);
  f.depth.resize(n);
  f.stats = r.render(scene, camera_pose(cam, x, y, yaw), {}, 0.0f, 0, {f.yuyv, f.labels, f.depth});
  return f;
}

// Analytic pinhole: camera at (0, 0, h), optical axis (cos p, 0, -sin p), right (0, -1, 0),
// down (-sin p, 0, -cos p). For a world point q: d = q - c; X = d.right, Y = d.down,
// Z = d.forward; u = cx + fx X / Z, v = cy + fy Y / Z.
void analytic(const CameraModel& m, double x, double y, double z, double& u, double& v,
              double& zc) {
  const double p = m.pitch_deg * kDeg, dz = z - m.height_mm;
  const double X = -y;
  const double Y = -std::sin(p) * x - std::cos(p) * dz;
  zc = std::cos(p) * x - std::sin(p) * dz;
  u = m.cx + m.fx * X / zc;
  v = m.cy + m.fy * Y / zc;
}

std::uint8_t label_at(const Frame& f, const CameraModel& m, double u, double v) {
  const auto iu = static_cast<std::size_t>(std::lround(u)),
             iv = static_cast<std::size_t>(std::lround(v));
  return f.labels[iv * m.width + iu];
}

TEST(SimGeometry, AFloorPointLandsOnTheAnalyticPixelAndIsFloorAtItsDepth) {
  const CameraModel cam = test::small_camera();
  const Frame f = render(test::quiet_world(), cam);
  for (const auto& [x, y] : {std::pair{1000.0, 150.0}, {700.0, -200.0}, {2500.0, 400.0}}) {
    double u = 0, v = 0, zc = 0;
    analytic(cam, x, y, 0.0, u, v, zc);
    ASSERT_GE(u, 0);
    ASSERT_LT(u, cam.width);
    ASSERT_GE(v, 0);
    ASSERT_LT(v, cam.height);
    EXPECT_EQ(label_at(f, cam, u, v), static_cast<std::uint8_t>(Label::kFloor)) << x << "," << y;
    const auto iu = static_cast<std::size_t>(std::lround(u)),
               iv = static_cast<std::size_t>(std::lround(v));
    // Rounding to the pixel moves the ray by up to half a pixel: allow that in depth.
    EXPECT_NEAR(f.depth[iv * cam.width + iu], zc, zc * 0.02) << x << "," << y;
    double pu = 0, pv = 0;
    ASSERT_TRUE(project(cam, camera_pose(cam, 0, 0, 0),
                        {static_cast<float>(x), static_cast<float>(y), 0.0f}, pu, pv));
    EXPECT_NEAR(pu, u, 1e-3);
    EXPECT_NEAR(pv, v, 1e-3);
  }
}

TEST(SimGeometry, RowsAboveTheHorizonSeeNothingOnAnEmptyFloor) {
  CameraModel cam = test::small_camera();
  cam.pitch_deg = 5;  // horizon at v = cy - fy tan(5 deg), inside the image
  World w = test::quiet_world();
  w.view_range_mm = 1.0e6;
  const Frame f = render(w, cam);
  const double horizon = cam.cy - cam.fy * std::tan(5 * kDeg);
  for (std::uint32_t v = 0; v < cam.height; ++v) {
    const std::uint8_t l = f.labels[v * cam.width + cam.width / 2];
    if (v < horizon - 1) {
      EXPECT_EQ(l, static_cast<std::uint8_t>(Label::kNotVisible)) << v;
    } else if (v > horizon + 1) {
      EXPECT_EQ(l, static_cast<std::uint8_t>(Label::kFloor)) << v;
    }
  }
}

TEST(SimGeometry, ABoxTopEdgeIsWhereTheCameraModelPutsIt) {
  const CameraModel cam = test::small_camera();
  World w = test::quiet_world();
  w.obstacles.push_back(test::box_at(1500, 0, 400, 2000, 200));  // lower than the camera
  const Frame f = render(w, cam);
  // Seen from above, the silhouette's top is the far top edge at x = 1700, z = 200.
  double u = 0, v_top = 0, zc = 0;
  analytic(cam, 1700, 0, 200, u, v_top, zc);
  double v_base = 0;
  analytic(cam, 1300, 0, 0, u, v_base, zc);  // the near bottom edge
  int first = -1, last = -1;
  for (std::uint32_t v = 0; v < cam.height; ++v) {
    if (f.labels[v * cam.width + cam.width / 2] == static_cast<std::uint8_t>(Label::kObstacle)) {
      if (first < 0) first = static_cast<int>(v);
      last = static_cast<int>(v);
    }
  }
  EXPECT_NEAR(first, v_top, 1.0);
  EXPECT_NEAR(last, v_base, 1.0);
}

TEST(SimGeometry, DistortionIsInvertedByUndistort) {
  CameraModel cam = test::small_camera();
  cam.distortion = {-0.25, 0.08, 0.001, -0.0005, 0.0};
  for (const auto& [x, y] : {std::pair{0.3, -0.2}, {-0.5, 0.35}, {0.01, 0.02}}) {
    double xd = 0, yd = 0, xn = 0, yn = 0;
    distort(cam, x, y, xd, yd);
    undistort(cam, xd, yd, xn, yn);
    EXPECT_NEAR(xn, x, 1e-6);
    EXPECT_NEAR(yn, y, 1e-6);
  }
}

TEST(SimGeometry, WithBarrelDistortionAFloorPointLandsOnItsDistortedPixel) {
  CameraModel cam = test::small_camera();
  cam.distortion = {-0.25, 0.05, 0.0, 0.0, 0.0};
  World w = test::quiet_world();
  w.obstacles.push_back(test::box_at(1500, 500, 200, 200, 200));
  const Frame f = render(w, cam);
  double u = 0, v = 0;
  ASSERT_TRUE(project(cam, camera_pose(cam, 0, 0, 0), {1500.0f, 500.0f, 100.0f}, u, v));
  EXPECT_EQ(label_at(f, cam, u, v), static_cast<std::uint8_t>(Label::kObstacle));
  ASSERT_TRUE(project(cam, camera_pose(cam, 0, 0, 0), {1500.0f, -500.0f, 0.0f}, u, v));
  EXPECT_EQ(label_at(f, cam, u, v), static_cast<std::uint8_t>(Label::kFloor));
}

TEST(SimGeometry, TapePaperAndCoveringAreFloorButLookDifferent) {
  const CameraModel cam = test::small_camera();
  World w = test::quiet_world();
  FloorPatch tape;
  tape.kind = PatchKind::kTape;
  tape.x_mm = 1000;
  tape.length_mm = 100;
  tape.width_mm = 2000;
  w.patches.push_back(tape);
  const Frame f = render(w, cam);
  double u = 0, v = 0, zc = 0;
  analytic(cam, 1000, 0, 0, u, v, zc);
  EXPECT_EQ(label_at(f, cam, u, v), static_cast<std::uint8_t>(Label::kFloor));
  const std::size_t on = static_cast<std::size_t>(std::lround(v)) * cam.width + cam.width / 2;
  analytic(cam, 1500, 0, 0, u, v, zc);
  const std::size_t off = static_cast<std::size_t>(std::lround(v)) * cam.width + cam.width / 2;
  // YUYV: luma at even byte offsets.
  EXPECT_LT(f.yuyv[on * 2] + 40, f.yuyv[off * 2]) << "tape is darker than the floor";
}

TEST(SimGeometry, ADitchIsAnObstacleSeenBelowTheFloor) {
  const CameraModel cam = test::small_camera();
  World w = test::quiet_world();
  Obstacle d;
  d.kind = ObstacleKind::kDitch;
  d.x_mm = 1200;
  d.length_mm = 400;
  d.width_mm = 2000;
  d.depth_mm = 300;
  w.obstacles.push_back(d);
  const Frame f = render(w, cam);
  double u = 0, v = 0, zc = 0;
  analytic(cam, 1300, 0, 0, u, v, zc);  // floor level over the ditch: the ray goes in
  const std::size_t i = static_cast<std::size_t>(std::lround(v)) * cam.width + cam.width / 2;
  EXPECT_EQ(f.labels[i], static_cast<std::uint8_t>(Label::kObstacle));
  EXPECT_GT(f.depth[i], zc) << "the surface seen is below the floor, farther than the floor point";
}

TEST(SimGeometry, AFloorColouredBoxIsLabelledObstacle) {
  const CameraModel cam = test::small_camera();
  World w = test::quiet_world();
  Obstacle b = test::box_at(1500, 0, 300, 300, 250);
  b.floor_coloured = true;
  w.obstacles.push_back(b);
  const Frame f = render(w, cam);
  double u = 0, v = 0;
  ASSERT_TRUE(project(cam, camera_pose(cam, 0, 0, 0), {1350.0f, 0.0f, 120.0f}, u, v));
  EXPECT_EQ(label_at(f, cam, u, v), static_cast<std::uint8_t>(Label::kObstacle));
}

TEST(SimGeometry, TheRenderIsAPureFunctionOfSceneAndFrameIndex) {
  const CameraModel cam = test::small_camera();
  World w = test::quiet_world();
  w.camera.noise = 3.0;
  w.floor.texture = Texture::kParquet;
  w.obstacles.push_back(test::box_at(1500, 200, 300, 300, 250));
  EXPECT_EQ(render(w, cam).yuyv, render(w, cam).yuyv);
  World other = w;
  other.seed = 2;
  EXPECT_NE(render(w, cam).yuyv, render(other, cam).yuyv);
}

}  // namespace
}  // namespace ge::hal::sim
