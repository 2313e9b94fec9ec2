// The simulator's motion-lane stand-in (host/app/sim_ground_features.hpp): corners on the
// true floor, gathered where the floor has texture (tape), and tracked to the next pose; the
// ground test's wrong points, low on obstacles; the obstacle features the test fails,
// triangulated into the robot frame with the stated depth error.

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "hal/sim/sim_camera.hpp"
#include "hal/sim/sim_world.hpp"
#include "host/app/sim_ground_features.hpp"
#include "sim_test_support.hpp"

namespace ge::app {
namespace {

namespace sim = hal::sim;

// A plain floor with a dark tape strip across the view 900 mm ahead and a box beside it.
sim::World taped_world() {
  sim::World w = test::quiet_world();
  sim::FloorPatch tape;
  tape.kind = sim::PatchKind::kTape;
  tape.x_mm = 900;
  tape.y_mm = 0;
  tape.length_mm = 800;
  tape.width_mm = 60;
  tape.yaw_deg = 90;
  w.patches.push_back(tape);
  w.obstacles.push_back(test::box_at(1600, 450, 300, 300, 400));
  return w;
}

struct Frame {
  std::vector<std::uint8_t> luma;
  sim::GroundTruth truth;
};

Frame capture(const sim::World& w, const sim::CameraModel& m) {
  core::ManualClock clock;
  sim::SimWorld world(w, {}, clock);
  sim::SimCamera cam(world, m, 0);
  EXPECT_TRUE(cam.start().ok());
  std::vector<std::uint8_t> yuyv(cam.format().frame_bytes());
  const core::Result<hal::FrameInfo> f = cam.capture(yuyv, 0);
  EXPECT_TRUE(f.ok());
  Frame out;
  out.luma.resize(yuyv.size() / 2);
  for (std::size_t i = 0; i < out.luma.size(); ++i) out.luma[i] = yuyv[2 * i];
  out.truth = *cam.truth(f->sequence);
  return out;
}

vision::ConstPlaneView view_of(const Frame& f, const sim::CameraModel& m) {
  const int w = static_cast<int>(m.width), h = static_cast<int>(m.height);
  return vision::ConstPlaneView{f.luma.data(), w, h, w};
}

bool floor_at(const Frame& f, const sim::CameraModel& m, vision::ImagePoint p) {
  return f.truth.labels[static_cast<std::size_t>(p.y) * m.width + static_cast<std::size_t>(p.x)] ==
         static_cast<std::uint8_t>(sim::Label::kFloor);
}

// Every test looks at the taped world's first frame from the start pose.
// The tests of the floor points take the perfect ground test (no obstacle features).
constexpr GroundTest kPerfect{0.0, 40.0};

class SimGroundFeaturesTest : public ::testing::Test {
 protected:
  const sim::World w = taped_world();
  const sim::CameraModel m = test::small_camera();
  const Frame f = capture(w, m);
};

TEST_F(SimGroundFeaturesTest, CornersLieOnTheTrueFloorAndGatherOnTheTape) {
  SimGroundFeatures features(m, 1, 16, FeatureChoice::kCorners, 1, kPerfect);
  features.select(view_of(f, m), f.truth);
  const std::vector<sim::Vec3>& pts = features.floor_points();
  ASSERT_GE(pts.size(), 4u) << "the tape's edges and ends are corners";
  auto on_tape = [](const sim::Vec3& p) {  // within ~40 mm of the tape's outline
    return std::abs(p.x - 900) < 30 + 40 && std::abs(p.y) < 400 + 40;
  };
  for (const sim::Vec3& p : pts) {
    EXPECT_EQ(p.z, 0.0f);
    EXPECT_FALSE(std::abs(p.x - 1600) < 150 + 20 && std::abs(p.y - 450) < 150 + 20)
        << "not under the box: " << p.x << ", " << p.y;
  }
  // The strongest corners come first (goodFeaturesToTrack's order): the tape's ends. The
  // weaker ones on this noise-free floor are its shading's 8-bit steps.
  EXPECT_TRUE(on_tape(pts[0])) << pts[0].x << ", " << pts[0].y;
  EXPECT_TRUE(on_tape(pts[1])) << pts[1].x << ", " << pts[1].y;
}

TEST_F(SimGroundFeaturesTest, UniformPointsSpreadOverTheTrueFloorAndFollowTheirSeed) {
  SimGroundFeatures a(m, 1, 16, FeatureChoice::kUniform, 7, kPerfect),
      b(m, 1, 16, FeatureChoice::kUniform, 7, kPerfect);
  SimGroundFeatures other(m, 1, 16, FeatureChoice::kUniform, 8, kPerfect);
  a.select(view_of(f, m), f.truth);
  b.select(view_of(f, m), f.truth);
  other.select(view_of(f, m), f.truth);
  ASSERT_EQ(a.floor_points().size(), 16u) << "a mostly free view gives all it wants";
  int near = 0, far = 0, left = 0, right = 0;
  for (std::size_t k = 0; k < 16; ++k) {
    const sim::Vec3& p = a.floor_points()[k];
    EXPECT_EQ(p.x, b.floor_points()[k].x) << "same seed, same points";
    EXPECT_FALSE(std::abs(p.x - 1600) < 170 && std::abs(p.y - 450) < 170) << "not under the box";
    (p.x < 900 ? near : far) += 1;
    (p.y > 0 ? left : right) += 1;
  }
  EXPECT_GT(near, 0);
  EXPECT_GT(far, 0);
  EXPECT_GT(left, 0);
  EXPECT_GT(right, 0);
  EXPECT_NE(a.floor_points()[0].x, other.floor_points()[0].x) << "another seed, other points";
}

TEST_F(SimGroundFeaturesTest, TrackedPointsFollowTheCameraAndVanishWhenHiddenOrOutOfView) {
  SimGroundFeatures features(m, 1, 16, FeatureChoice::kUniform, 1, kPerfect);
  features.select(view_of(f, m), f.truth);
  const std::size_t n = features.floor_points().size();
  ASSERT_GE(n, 4u);
  core::ManualClock clock;
  const sim::SimWorld world(w, {}, clock);
  std::vector<vision::ImagePoint> here, ahead;
  features.track(world.scene(), 0, 0, 0, here);
  ASSERT_EQ(here.size(), n) << "from where they were found, every point is in view";
  for (const vision::ImagePoint& p : here) EXPECT_TRUE(floor_at(f, m, p)) << p.x << "," << p.y;
  // 200 mm back: the same floor points, farther, appear higher in the image; 600 mm on,
  // those nearer than the view's lowest ray (about 320 mm ahead) have left it.
  features.track(world.scene(), -200, 0, 0, ahead);
  ASSERT_EQ(ahead.size(), n);
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_LE(ahead[k].y, here[k].y) << "point " << k;
    if (features.floor_points()[k].x < 3000) {
      EXPECT_LT(ahead[k].y, here[k].y) << "point " << k;
    }
  }
  features.track(world.scene(), 600, 0, 0, ahead);
  std::size_t beyond = 0;
  for (const sim::Vec3& p : features.floor_points()) beyond += p.x > 600 + 330 ? 1 : 0;
  EXPECT_LE(ahead.size(), beyond) << "none nearer than the lowest ray (some beside the view)";
  EXPECT_LT(beyond, n);
  // Turned around: none in view.
  features.track(world.scene(), 0, 0, M_PI, ahead);
  EXPECT_TRUE(ahead.empty());
  // A wall 450..550 mm ahead hides every point beyond it (the tape's among them).
  sim::World walled = w;
  walled.obstacles.push_back(test::box_at(500, 0, 100, 3000, 1000));
  const sim::SimWorld walled_world(walled, {}, clock);
  features.track(walled_world.scene(), 0, 0, 0, ahead);
  std::size_t before_wall = 0;
  for (const sim::Vec3& p : features.floor_points()) before_wall += p.x < 450 ? 1 : 0;
  EXPECT_EQ(ahead.size(), before_wall) << "points seen through a wall";
  EXPECT_LT(before_wall, n);
}

TEST_F(SimGroundFeaturesTest, NoneWantedOrNoTruthGivesNone) {
  SimGroundFeatures none(m, 1, 0);
  none.select(view_of(f, m), f.truth);
  EXPECT_TRUE(none.floor_points().empty());
  SimGroundFeatures wrong_size(m, 2, 16);  // expects 80 x 60 luma
  wrong_size.select(view_of(f, m), f.truth);
  EXPECT_TRUE(wrong_size.floor_points().empty());
  SimGroundFeatures some(m, 1, 16);
  sim::GroundTruth invalid = f.truth;
  invalid.valid = false;
  some.select(view_of(f, m), invalid);
  EXPECT_TRUE(some.floor_points().empty());
}

TEST_F(SimGroundFeaturesTest, WorkingResolutionPointsAreCapturePointsOverTheFactor) {
  // The luma at half resolution (every other pixel of every other row).
  std::vector<std::uint8_t> half(80 * 60);
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 80; ++x) half[y * 80 + x] = f.luma[(2 * y) * 160 + 2 * x];
  SimGroundFeatures features(m, 2, 16, FeatureChoice::kUniform, 1, kPerfect);
  features.select(vision::ConstPlaneView{half.data(), 80, 60, 80}, f.truth);
  ASSERT_FALSE(features.floor_points().empty());
  core::ManualClock clock;
  const sim::SimWorld world(w, {}, clock);
  std::vector<vision::ImagePoint> pts;
  features.track(world.scene(), 0, 0, 0, pts);
  ASSERT_EQ(pts.size(), features.floor_points().size());
  for (const vision::ImagePoint& p : pts) {
    EXPECT_GE(p.x, 0);
    EXPECT_LT(p.x, 80);
    EXPECT_GE(p.y, 0);
    EXPECT_LT(p.y, 60);
    EXPECT_TRUE(floor_at(f, m, {p.x * 2 + 1, p.y * 2 + 1}));
  }
}

// The ground test's bound against its derivation done numerically: a point P at height h
// projects from the camera centre C (height H) onto the floor at C + (P - C) H / (H - h);
// after the camera moves by b, the projection has moved by (the floor point would not
// move at all) the error whose size the test compares with e.
TEST(GroundTest, PassesWhatTheFloorProjectionsMotionCannotTellFromTheFloor) {
  const GroundTest t{300.0, 40.0};
  EXPECT_TRUE(t.passes(0.0, 300.0));
  EXPECT_TRUE(t.passes(35.0, 300.0)) << "bound 40 * 300 / 340 = 35.3 mm";
  EXPECT_FALSE(t.passes(36.0, 300.0));
  EXPECT_TRUE(t.passes(-46.0, 300.0)) << "in a ditch: 40 * 300 / 260 = 46.2 mm";
  EXPECT_FALSE(t.passes(-47.0, 300.0));
  EXPECT_FALSE(t.passes(300.0, 300.0)) << "at or above the camera";
  EXPECT_FALSE(t.passes(500.0, 300.0));
  const GroundTest perfect{0.0, 40.0};
  EXPECT_TRUE(perfect.passes(0.0, 300.0));
  EXPECT_FALSE(perfect.passes(1.0, 300.0));
  EXPECT_FALSE(perfect.passes(-1.0, 300.0));

  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int passed = 0, failed = 0;
  for (int i = 0; i < 2000; ++i) {
    const double cam_h = 200 + 300 * u01(rng), b = 50 + 600 * u01(rng), e = 10 + 60 * u01(rng);
    const double h = -100 + 250 * u01(rng);
    if (h >= cam_h) continue;
    const double px = 3000 * u01(rng) - 1500, py = 500 + 3000 * u01(rng);
    const double a = 2 * M_PI * u01(rng);
    const double cx0 = 0, cy0 = 0, cx1 = b * std::cos(a), cy1 = b * std::sin(a);
    auto proj = [&](double cx, double cy, double& gx, double& gy) {
      const double s = cam_h / (cam_h - h);
      gx = cx + (px - cx) * s;
      gy = cy + (py - cy) * s;
    };
    double g0x, g0y, g1x, g1y;
    proj(cx0, cy0, g0x, g0y);
    proj(cx1, cy1, g1x, g1y);
    const double err = std::hypot(g1x - g0x, g1y - g0y);
    if (std::abs(err - e) < 1e-6 * e) continue;  // on the bound itself
    const bool want = err < e;
    EXPECT_EQ((GroundTest{b, e}.passes(h, cam_h)), want)
        << "h " << h << " H " << cam_h << " b " << b;
    (want ? passed : failed) += 1;
  }
  EXPECT_GT(passed, 100);
  EXPECT_GT(failed, 100);
}

// A wide box 700 mm ahead (near face at x = 700, 400 mm tall), its foot large in the view,
// seen from the start pose; the default ground test (300 mm, 40 mm).
class SimGroundFeaturesObstacles : public ::testing::Test {
 protected:
  static sim::World box_world() {
    sim::World w = test::quiet_world();
    w.obstacles.push_back(test::box_at(800, 0, 200, 1200, 400));
    return w;
  }
  const sim::World w = box_world();
  const sim::CameraModel m = test::small_camera();
  const Frame f = capture(w, m);
  const GroundTest t;
};

// The test's default baseline passes features on the box's lowest 35 mm, kept as points on
// its face and tracked like the floor's.
TEST_F(SimGroundFeaturesObstacles, TheTestPassesFeaturesLowOnAnObstacleAndTheyAreTracked) {
  SimGroundFeatures features(m, 1, 64, FeatureChoice::kUniform, 3, t);
  features.select(view_of(f, m), f.truth);
  const std::vector<sim::Vec3>& pts = features.floor_points();
  ASSERT_EQ(pts.size(), 64u);
  std::size_t on_box = 0;
  for (const sim::Vec3& p : pts) {
    if (p.z == 0.0f) {
      EXPECT_LT(p.x, 700.0f) << "floor points before the box";
      continue;
    }
    ++on_box;
    EXPECT_GT(p.z, 0.0f);
    EXPECT_LT(p.z, 40.0 * 300 / 340 + 1.0) << "only the lowest 35 mm pass";
    EXPECT_NEAR(p.x, 700.0f, 3.0f) << "on the box's near face";
    EXPECT_LE(std::abs(p.y), 600.0f + 3.0f);
  }
  EXPECT_GT(on_box, 0u) << "the foot strip is a few percent of the floor-and-foot pixels";
  EXPECT_LT(on_box, pts.size() / 4);

  // Tracked: from the same pose every point is where it was found (the box's own face does
  // not hide its points).
  core::ManualClock clock;
  const sim::SimWorld world(w, {}, clock);
  std::vector<vision::ImagePoint> here;
  features.track(world.scene(), 0, 0, 0, here);
  ASSERT_EQ(here.size(), pts.size());
  std::size_t on_box_pixels = 0;
  for (const vision::ImagePoint& p : here)
    on_box_pixels +=
        f.truth.labels[static_cast<std::size_t>(p.y) * m.width + static_cast<std::size_t>(p.x)] ==
                static_cast<std::uint8_t>(sim::Label::kObstacle)
            ? 1
            : 0;
  EXPECT_GE(on_box_pixels + 2, on_box) << "the box's points fall on its pixels";
  // 2 m on, past the box and turned to face it, the near face looks away: its points
  // are hidden (behind the box), the floor points before it are out of view.
  std::vector<vision::ImagePoint> behind;
  features.track(world.scene(), 2000, 0, M_PI, behind);
  EXPECT_TRUE(behind.empty()) << behind.size() << " seen through the box";

  // The perfect test takes none of them.
  SimGroundFeatures perfect(m, 1, 64, FeatureChoice::kUniform, 3, kPerfect);
  perfect.select(view_of(f, m), f.truth);
  for (const sim::Vec3& p : perfect.floor_points()) EXPECT_EQ(p.z, 0.0f);
}

// The features the test fails, below the camera, are on the box's near face (its top,
// 400 mm up, is above the camera and out of sight); tracked, they come in the robot's frame
// with the triangulation's error along the ray, sigma = Z^2 0.5 / (f b).
TEST_F(SimGroundFeaturesObstacles, FailedFeaturesAreOnTheFaceBelowTheCameraInTheRobotFrame) {
  SimGroundFeatures features(m, 1, 16, FeatureChoice::kUniform, 3, t, 32);
  features.select(view_of(f, m), f.truth);
  const std::vector<sim::Vec3>& obs = features.obstacle_points();
  ASSERT_EQ(obs.size(), 32u);
  for (const sim::Vec3& p : obs) {
    EXPECT_FALSE(t.passes(p.z, 300.0)) << "z " << p.z;
    EXPECT_GT(p.z, 35.0f);
    EXPECT_LT(p.z, 300.0f) << "below the horizon: lower than the camera";
    EXPECT_NEAR(p.x, 700.0f, 3.0f) << "on the box's near face";
    EXPECT_LE(std::abs(p.y), 603.0f);
  }
  // The ground points are those of a stand-in without obstacle features (own generator).
  SimGroundFeatures plain(m, 1, 16, FeatureChoice::kUniform, 3, t, 0);
  plain.select(view_of(f, m), f.truth);
  ASSERT_EQ(plain.floor_points().size(), features.floor_points().size());
  for (std::size_t k = 0; k < plain.floor_points().size(); ++k) {
    EXPECT_EQ(plain.floor_points()[k].x, features.floor_points()[k].x);
    EXPECT_EQ(plain.floor_points()[k].y, features.floor_points()[k].y);
  }
  EXPECT_TRUE(plain.obstacle_points().empty());

  core::ManualClock clock;
  const sim::SimWorld world(w, {}, clock);
  std::vector<mapping::FeaturePoint> out;
  // The robot 100 mm back of the start, turned 0.2 rad left: robot-frame coordinates.
  const double rx = -100, ry = 0, yaw = 0.2;
  const sim::CameraPose pose = sim::camera_pose(m, rx, ry, yaw);
  const double k = 0.5 / (m.fx * t.baseline_mm);
  std::vector<double> g;  // normalised errors
  for (int rep = 0; rep < 40; ++rep) {
    features.track_obstacles(world.scene(), rx, ry, yaw, out);
    std::size_t j = 0;
    for (const sim::Vec3& p : obs) {
      double u = 0, v = 0;
      if (!sim::project(m, pose, p, u, v) || u < 0 || v < 0 || u >= m.width || v >= m.height)
        continue;
      ASSERT_LT(j, out.size());
      const mapping::FeaturePoint& q = out[j++];
      // Back to the world, then compared along the ray from the camera.
      const double wx = rx + std::cos(yaw) * q.x_mm - std::sin(yaw) * q.y_mm;
      const double wy = ry + std::sin(yaw) * q.x_mm + std::cos(yaw) * q.y_mm;
      const sim::Vec3 d = p - pose.origin;
      const double z = d.x * pose.forward.x + d.y * pose.forward.y + d.z * pose.forward.z;
      const double scale = (wx - pose.origin.x) / d.x;
      EXPECT_NEAR((wy - pose.origin.y), scale * d.y, 1.5) << "along the ray";
      EXPECT_NEAR(static_cast<double>(q.z_mm) - pose.origin.z, scale * d.z, 1.5) << "along the ray";
      g.push_back((scale - 1.0) / (k * z));
    }
    ASSERT_EQ(j, out.size()) << "every feature in view is given, none else";
  }
  ASSERT_GT(g.size(), 600u);
  const double mean = std::accumulate(g.begin(), g.end(), 0.0) / static_cast<double>(g.size());
  double var = 0;
  for (const double e : g) var += (e - mean) * (e - mean);
  const double sd = std::sqrt(var / static_cast<double>(g.size() - 1));
  EXPECT_NEAR(mean, 0.0, 0.15);
  EXPECT_NEAR(sd, 1.0, 0.15) << "depth error sigma = Z^2 0.5 / (f b)";
  // Turned around, or 2 m on behind the box facing it: none.
  features.track_obstacles(world.scene(), 0, 0, M_PI, out);
  EXPECT_TRUE(out.empty());
  features.track_obstacles(world.scene(), 2000, 0, M_PI, out);
  EXPECT_TRUE(out.empty()) << out.size() << " seen through the box";
}

}  // namespace
}  // namespace ge::app
