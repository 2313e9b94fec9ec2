#pragma once
// The simulator's stand-in for the motion lane (a later issue), which hands the segmentation
// its ground feature points (floor_segmenter.hpp: seeds and the decal fill's start points).
// The motion lane will be Gittoes & Green III.A: the image's strongest corners by the
// smaller eigenvalue of the gradient matrix, global maxima no two of which share an 8 pixel
// neighbourhood, tracked into the next frame (Lucas-Kanade); a feature is on the ground when
// its tracked motion matches the ground plane's (within 4 cm). Here:
//   - select() takes a frame's features on its true floor: only pixels whose 9 x 9
//     capture-pixel neighbourhood is all floor (a feature on an obstacle's outline would fail
//     the ground test). Which pixels (FeatureChoice): uniformly random ones (the default), or
//     the paper's corners (OpenCV's goodFeaturesToTrack: the same minimum-eigenvalue rule,
//     minDistance 8, on the luma at working resolution). Corners gather where the floor has
//     texture, tape and seams (the paper's section V), but also next to obstacles' bases,
//     and the segmentation is not ready for that: on `scripts/trials --seed 1` (100 rooms)
//     the navigation reached 74/99 goals with 5 collision trials, against 81/99 and 2 with
//     uniform points; on the segmentation views (seeds 1 / 3) false obstacle 0.0514 /
//     0.0544 against 0.0502 / 0.0527 (session 11 note on issue 4; both with the perfect
//     ground test, before the wrong points below).
//   - the ground test is not perfect, and select() says so: a feature at height h on an
//     obstacle (or -h in a ditch) projects onto the floor from the camera (height H) at
//     C + (P - C) H / (H - h), which moves with the camera centre C; over a baseline of b
//     of travel its projected motion is off the floor's by b |h| / (H - h), so the paper's
//     test (within e = 40 mm) passes every obstacle feature with b |h| / (H - h) < e, the
//     feet of boxes, walls and legs (about 35 mm at b = 300 mm, the paper's one-second
//     vectors at 300 mm/s, H = 300 mm). GroundTest sets b and e; b = 0 takes the true floor
//     alone (a perfect test). Such a feature is kept as its 3D point and tracked like the
//     rest: it is a wrong ground point the segmentation must survive.
//   - track(): each feature's floor point (the pixel's ray met with the floor plane) is seen
//     again from the next frame's true camera pose (a perfect tracker) and dropped when it
//     leaves the image or an obstacle hides it (a tracker loses a covered patch). Without it
//     a point was the last frame's pixel, and `--trials` views are 0.3 s apart: points had
//     slid onto obstacle faces (obstacle miss, seeds 1 / 3: 0.0249 / 0.0371 stale,
//     0.0232 / 0.0339 tracked; false obstacle 0.0487 / 0.0508 and 0.0502 / 0.0527).
//   - the features the test fails are obstacle features (the paper's red vectors), and the
//     motion lane hands those below the horizon to the seed lane and the grid as 3D points
//     (mapping::FeaturePoint): with the robot's own motion known, a feature's track gives its depth
//     (the parallax over the baseline). select() takes up to obstacle_wanted of them from
//     the obstacles' interior (9 x 9 capture pixels all obstacle) whose rendered point
//     fails the test, by the same choice (random, or corners among them);
//     track_obstacles() sees them again from the next pose, as track() does, and gives each
//     in the robot frame with the triangulation's error along its ray: depth Z off by a
//     normal error of sigma = Z^2 s / (f b), s = 0.5 working pixels of tracking error, f
//     the working focal length, b the test's baseline (6 mm at 1 m, 54 mm at 3 m with the sim's 60
//     degree camera at 320 x 240).
// Not on the robot's per-frame path (it is the simulator's, like the renderer): it allocates
// at start-up and reuses its buffers.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "hal/sim/camera_model.hpp"
#include "hal/sim/scene.hpp"
#include "hal/sim/sim_camera.hpp"
#include "host/mapping/grid_types.hpp"
#include "host/vision/floor_seeds.hpp"
#include "host/vision/image.hpp"

namespace ge::app {

enum class FeatureChoice : std::uint8_t { kUniform, kCorners };

// The motion lane's ground test (Gittoes & Green III.A, above).
struct GroundTest {
  double baseline_mm = 300.0;  // camera travel between the two views compared; 0: perfect test
  double threshold_mm = 40.0;  // the paper's 4 cm
  // Whether a feature at height h_mm (negative in a ditch), seen from camera_z_mm, passes.
  [[nodiscard]] bool passes(double h_mm, double camera_z_mm) const noexcept;
};

class SimGroundFeatures {
 public:
  // model: the capture camera; factor: capture pixels per working pixel; wanted: features
  // per frame (at most); seed: of the uniform choice's generator (deterministic runs).
  // obstacle_wanted: obstacle features per frame (at most; 0: none).
  SimGroundFeatures(const hal::sim::CameraModel& model, int factor, std::uint32_t wanted,
                    FeatureChoice choice = FeatureChoice::kUniform, std::uint64_t seed = 1,
                    GroundTest test = {}, std::uint32_t obstacle_wanted = 0);

  // After a frame: its features that pass the ground test (the true floor's, and the
  // obstacles' that the test cannot tell from it), kept as points in the world frame.
  // luma at working resolution; truth (capture resolution, with depth) of the same frame.
  void select(const vision::ConstPlaneView& luma, const hal::sim::GroundTruth& truth);
  // Before the next frame: where the kept points are seen from the camera of the robot at
  // (x_mm, y_mm, yaw_rad), in working pixels; out is cleared first.
  void track(const hal::sim::Scene& scene, double x_mm, double y_mm, double yaw_rad,
             std::vector<vision::ImagePoint>& out) const;
  // Before the next frame: the kept obstacle features seen from the robot at (x_mm, y_mm,
  // yaw_rad), triangulated (with the error above) into that robot's frame; out is cleared
  // first.
  void track_obstacles(const hal::sim::Scene& scene, double x_mm, double y_mm, double yaw_rad,
                       std::vector<mapping::FeaturePoint>& out);
  // The kept points (z = 0 on the floor, the obstacles' heights otherwise).
  [[nodiscard]] const std::vector<hal::sim::Vec3>& floor_points() const noexcept { return points_; }
  // The kept obstacle features (world frame, true positions).
  [[nodiscard]] const std::vector<hal::sim::Vec3>& obstacle_points() const noexcept {
    return obstacle_points_;
  }

 private:
  hal::sim::CameraModel model_;
  int factor_;
  std::uint32_t wanted_;
  FeatureChoice choice_;
  std::uint64_t rng_;
  std::uint64_t obstacle_rng_;  // obstacle features' choice and triangulation error
  GroundTest test_;
  // Whether the point p is seen from the camera at pose (in view and not hidden), and where
  // (working pixels).
  [[nodiscard]] bool visible(const hal::sim::Scene& scene, const hal::sim::CameraPose& pose,
                             const hal::sim::Vec3& p, vision::ImagePoint& at) const;
  // Up to wanted features among mask's non-zero pixels, by choice_, into corners_; rng: the
  // uniform choice's generator (the obstacle features have their own, so that the ground
  // points are the same with or without them).
  void choose(const vision::ConstPlaneView& luma, const cv::Mat& mask, std::uint32_t wanted,
              std::uint64_t& rng);

  std::uint32_t obstacle_wanted_;
  std::vector<hal::sim::Vec3> points_;
  std::vector<hal::sim::Vec3> obstacle_points_;
  cv::Mat floor_, interior_, mask_;  // capture-resolution floor, eroded; working mask
  cv::Mat obstacle_, obstacle_interior_, obstacle_mask_;  // the same for obstacle features
  // Per working pixel: an obstacle candidate's point (P = origin + depth * ray), valid where
  // mask_ is 128 (255: the floor's interior, 0: no candidate) or obstacle_mask_ is 255.
  std::vector<hal::sim::Vec3> point_at_;
  std::vector<cv::Point2f> corners_;
};

}  // namespace ge::app
