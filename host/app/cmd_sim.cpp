// `groundeye sim`: the perception pipeline in the simulated world (hal/sim), in lockstep:
// each frame the planner (or the scripted path) commands the motors, the world steps one camera
// period (physics, then the clock), the sensors are read and the pipeline is stepped once on this
// thread (PerceptionPipeline::step_once), so a run is reproducible to the byte from its
// seed. Writes a report folder: overlay PNGs, a trajectory plot, metrics.json.

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "hal/sim/random_world.hpp"
#include "hal/sim/sim_camera.hpp"
#include "hal/sim/sim_world.hpp"
#include "hal/sim/world_file.hpp"
#include "host/app/commands.hpp"
#include "host/app/distance_trials.hpp"
#include "host/app/drivers.hpp"
#include "host/app/map_files.hpp"
#include "host/app/perception_pipeline.hpp"
#include "host/app/robot_config.hpp"
#include "host/app/sim_ground_features.hpp"
#include "host/app/sim_navigation.hpp"
#include "host/core/clock.hpp"
#include "host/mapping/world_map.hpp"
#include "host/nav/planner.hpp"
#include "host/pipeline/grid_stage.hpp"
#include "host/pipeline/seed_lane.hpp"

#ifndef GE_VERSION
#define GE_VERSION "unknown"
#endif

namespace ge::app {

namespace {

namespace sim = hal::sim;
namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979;
constexpr const char* kScriptedPathNote =
    "the robot follows the world's scripted path (or the default straight-turn-straight "
    "path), open loop";
constexpr const char* kGoalNote =
    "the planner drives the robot to the world's goal (A* on the occupancy grid, reactive "
    "avoidance, speed governor), on a pose from the encoders and the IMU's yaw";
constexpr const char* kJoystickNote =
    "a scripted joystick drives the robot semi-autonomously (HMMR eq. 8: each stick input "
    "moves the goal; the planner avoids obstacles on the way)";

struct SimArgs {
  std::string config;
  std::string world;
  std::string out = "out/sim";
  std::uint32_t trials = 0;
  std::optional<std::uint64_t> seed;
  std::uint64_t frames = 0;
  std::uint32_t overlays = 6;
  std::uint32_t ground_points = 16;
  std::uint32_t obstacle_points = 32;
  std::string ground_features = "uniform";
  double ground_test_baseline_mm = GroundTest{}.baseline_mm;
  bool quiet = false;
  bool no_navigation = false;
  bool no_distance = false;
  double trial_seconds = 30.0;
  std::optional<std::uint32_t> only_trial;  // --trial K: just that one of the --trials rooms
};

// Lets one pipeline (its pool, stages and statistics) run over many trials, each with its
// own world and SimCamera: the pipeline holds a Camera& for its whole life.
class SwitchCamera final : public hal::Camera {
 public:
  void set(hal::Camera* camera) noexcept { camera_ = camera; }
  [[nodiscard]] core::Status start() override { return camera_->start(); }
  void stop() noexcept override {
    if (camera_ != nullptr) camera_->stop();
  }
  [[nodiscard]] hal::CameraFormat format() const noexcept override { return camera_->format(); }
  [[nodiscard]] core::Status set_controls(const hal::ExposureControls& c) override {
    return camera_->set_controls(c);
  }
  [[nodiscard]] core::Result<hal::FrameInfo> capture(std::span<std::uint8_t> dst,
                                                     core::Nanos timeout_ns) noexcept override {
    if (camera_ == nullptr) {
      return core::make_error(core::ErrorCode::kStopped, "groundeye sim: no camera between trials");
    }
    return camera_->capture(dst, timeout_ns);
  }

 private:
  hal::Camera* camera_ = nullptr;
};

// FNV-1a over everything a run produces that must be reproducible: frames, ground truth,
// sensor readings, poses. Two runs with one seed give one digest.
class Digest {
 public:
  void add(const void* data, std::size_t n) noexcept {
    const auto* p = static_cast<const std::uint8_t*>(data);
    for (std::size_t i = 0; i < n; ++i) h_ = (h_ ^ p[i]) * 0x100000001B3ull;
  }
  template <class T>
  void add_value(const T& v) noexcept {
    add(&v, sizeof v);
  }
  [[nodiscard]] std::string hex() const {
    char buf[20];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h_));
    return buf;
  }

 private:
  std::uint64_t h_ = 0xCBF29CE484222325ull;
};

// Segmentation scored against ground truth (issue 4's figures): floor = label kFloor, the
// prediction = the segment stage's floor mask, compared at working resolution.
struct SegmentationScore {
  std::uint64_t frames = 0;
  std::uint64_t pixels = 0, correct = 0;
  std::uint64_t obstacle = 0, obstacle_called_floor = 0;
  std::uint64_t floor = 0, floor_called_obstacle = 0;
  double tanimoto_sum = 0.0;
  std::uint64_t frames_tanimoto_ge_0_9 = 0;

  void add(const SegmentationScore& o) {
    frames += o.frames;
    pixels += o.pixels;
    correct += o.correct;
    obstacle += o.obstacle;
    obstacle_called_floor += o.obstacle_called_floor;
    floor += o.floor;
    floor_called_obstacle += o.floor_called_obstacle;
    tanimoto_sum += o.tanimoto_sum;
    frames_tanimoto_ge_0_9 += o.frames_tanimoto_ge_0_9;
  }
};

void score_frame(const pipeline::FrameRecord& f, const sim::GroundTruth& t, int capture_width,
                 int factor, SegmentationScore& s) {
  const vision::ConstPlaneView mask = f.floor_mask();
  std::uint64_t both = 0, either = 0;
  for (int y = 0; y < f.working_height(); ++y) {
    for (int x = 0; x < f.working_width(); ++x) {
      const std::size_t ti = static_cast<std::size_t>(y * factor + factor / 2) *
                                 static_cast<std::size_t>(capture_width) +
                             static_cast<std::size_t>(x * factor + factor / 2);
      const bool truth_floor = t.labels[ti] == static_cast<std::uint8_t>(sim::Label::kFloor);
      const bool pred_floor = mask.row(y)[x] != 0;
      ++s.pixels;
      if (truth_floor == pred_floor) ++s.correct;
      if (truth_floor) {
        ++s.floor;
        if (!pred_floor) ++s.floor_called_obstacle;
      } else {
        ++s.obstacle;
        if (pred_floor) ++s.obstacle_called_floor;
      }
      if (truth_floor && pred_floor) ++both;
      if (truth_floor || pred_floor) ++either;
    }
  }
  // HMMR eq. 7: Tanimoto index of the floor sets.
  const double tanimoto =
      either == 0 ? 1.0 : static_cast<double>(both) / static_cast<double>(either);
  ++s.frames;
  s.tanimoto_sum += tanimoto;
  if (tanimoto >= 0.9) ++s.frames_tanimoto_ge_0_9;
}

struct TrajectoryPoint {
  double x_mm, y_mm, odo_x_mm, odo_y_mm;
};

// A planner-driven run (issue 8's figures): outcome, the robot's path against the shortest
// collision-free path in the true map, why the planner stopped when it did.
struct NavigationResult {
  bool enabled = false;
  bool joystick = false;              // semi-autonomous (scripted stick) rather than to a goal
  sim::Goal goal;                     // the goal (joystick: the last one the stick set)
  bool reached = false;               // the planner stopped at the goal and truly is there
  double time_s = 0.0;                // when it was reached (or the run ended)
  double path_mm = 0.0;               // true distance driven until then
  std::optional<double> shortest_mm;  // shortest collision-free path (goal mode)
  double goal_error_mm = 0.0;         // true distance to the goal at the end
  double pose_error_mm = 0.0;         // the planner's pose (dead reckoning) against the truth
  std::string outcome;                // reached, collision, timeout, no path, ...
  std::uint64_t collisions = 0;       // while the planner drove (a trial's views are scripted)
  std::vector<std::pair<std::string, std::uint64_t>> stops;  // cycles per stop reason
  std::vector<nav::Pose> planned;                // the last planned path, for the picture
  std::vector<std::pair<double, double>> goals;  // joystick goals as they moved
  double slip_left = 0.0, slip_right = 0.0;      // estimated at the end
  // The segmentation of the drive's own frames (every one scored against the truth, as the
  // views are): what the map and the planner were fed, where the views' figures (issue 4's)
  // come from a short scripted path at the start. Not in the run's digest.
  SegmentationScore segmentation;
};

struct TrialResult {
  std::string world;
  std::uint64_t seed = 0;
  std::vector<std::string> scenarios;  // what the world contains (scenario_tags)
  std::uint64_t frames = 0;            // frames that reached the end of the pipeline
  std::uint64_t collisions = 0;
  std::vector<sim::CollisionEvent> events;
  double distance_mm = 0.0;
  double odometry_error_mm = 0.0;  // |odometry - truth| at the end (slip shows here)
  double final_x_mm = 0.0, final_y_mm = 0.0, final_yaw_deg = 0.0;
  std::uint64_t sonar_valid = 0, sonar_no_echo = 0, imu_samples = 0;
  SegmentationScore segmentation;
  // The same, frame by frame in the order scored (a trial's views: view k is entry k).
  std::vector<SegmentationScore> segmentation_by_frame;
  NavigationResult navigation;
  std::string digest;
  std::vector<std::string> images;
};

// The scenarios a world contains, for the per-scenario figures (issue 4: tape and paper on
// the floor, textured floors, lighting changes, floor-coloured obstacles). A world counts
// towards each scenario it contains; "plain" is a uniform floor with none of them.
std::vector<std::string> scenario_tags(const sim::World& w) {
  std::vector<std::string> tags;
  auto has_patch = [&](sim::PatchKind k) {
    return std::any_of(w.patches.begin(), w.patches.end(),
                       [k](const sim::FloorPatch& p) { return p.kind == k; });
  };
  if (has_patch(sim::PatchKind::kTape)) tags.emplace_back("tape");
  if (has_patch(sim::PatchKind::kPaper)) tags.emplace_back("paper");
  if (has_patch(sim::PatchKind::kSpecular)) tags.emplace_back("glossy patch");
  if (has_patch(sim::PatchKind::kCovering)) tags.emplace_back("floor covering change");
  if (w.floor.texture != sim::Texture::kUniform) {
    tags.emplace_back("textured floor");
    tags.emplace_back(std::string(sim::to_string(w.floor.texture)) + " floor");
  }
  if (!w.lighting.changes.empty()) tags.emplace_back("lighting change");
  if (w.lighting.auto_exposure) tags.emplace_back("auto exposure");
  if (w.lighting.white_balance_drift > 0) tags.emplace_back("white balance drift");
  if (std::any_of(w.obstacles.begin(), w.obstacles.end(),
                  [](const sim::Obstacle& o) { return o.floor_coloured; })) {
    tags.emplace_back("floor-coloured obstacle");
  }
  if (tags.empty()) tags.emplace_back("plain");
  return tags;
}

cv::Mat frame_bgr(const pipeline::FrameRecord& f, int width, int height) {
  const cv::Mat yuyv(height, width, CV_8UC2, const_cast<std::uint8_t*>(f.raw.data()));
  cv::Mat bgr;
  cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
  return bgr;
}

// Camera frame with the ground-truth floor outlined in green and, when the segmentation
// had a floor model, the predicted floor tinted blue.
void write_overlay(const pipeline::FrameRecord& f, const sim::GroundTruth& t, int width, int height,
                   const std::string& path, const std::string& caption) {
  cv::Mat bgr = frame_bgr(f, width, height);
  if (f.floor_valid) {
    const vision::ConstPlaneView m = f.floor_mask();
    const cv::Mat small(m.height, m.width, CV_8UC1, const_cast<std::uint8_t*>(m.data),
                        static_cast<std::size_t>(m.stride));
    cv::Mat mask;
    cv::resize(small, mask, bgr.size(), 0, 0, cv::INTER_NEAREST);
    cv::Mat tint(bgr.size(), CV_8UC3, cv::Scalar(255, 80, 0));
    cv::Mat blended;
    cv::addWeighted(bgr, 0.65, tint, 0.35, 0.0, blended);
    blended.copyTo(bgr, mask);
  }
  cv::Mat truth(height, width, CV_8UC1);
  for (int i = 0; i < width * height; ++i) {
    truth.data[i] =
        t.labels[static_cast<std::size_t>(i)] == static_cast<std::uint8_t>(sim::Label::kFloor) ? 255
                                                                                               : 0;
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(truth, contours, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(bgr, contours, -1, cv::Scalar(0, 255, 0), std::max(1, width / 320));
  const double scale = width / 640.0;
  cv::rectangle(bgr, cv::Point(0, 0), cv::Point(width, static_cast<int>(40 * scale) + 4),
                cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(bgr, caption, cv::Point(4, static_cast<int>(16 * scale) + 2),
              cv::FONT_HERSHEY_SIMPLEX, 0.45 * scale, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  cv::putText(bgr,
              f.floor_valid ? "green: true floor outline  blue: predicted floor"
                            : "green: true floor outline  (no floor model from the segmentation)",
              cv::Point(4, static_cast<int>(34 * scale) + 2), cv::FONT_HERSHEY_SIMPLEX,
              0.45 * scale, cv::Scalar(200, 255, 200), 1, cv::LINE_AA);
  if (!cv::imwrite(path, bgr)) throw std::runtime_error("cannot write " + path);
}

// A floor rectangle's corners, world mm, going round.
std::vector<std::pair<double, double>> rect_corners(const sim::FloorRect& r) {
  std::vector<std::pair<double, double>> pts;
  for (const auto& [su, sw] :
       {std::pair{1.0f, 1.0f}, {1.0f, -1.0f}, {-1.0f, -1.0f}, {-1.0f, 1.0f}}) {
    pts.emplace_back(r.cx + su * r.half_length * r.ux - sw * r.half_width * r.uy,
                     r.cy + su * r.half_length * r.uy + sw * r.half_width * r.ux);
  }
  return pts;
}

// The true obstacles' floor outlines for the map picture (circles as 24-gons): the parts the
// robot can hit (a desk's legs, not its top).
std::vector<MapPicture::Outline> true_outlines(const sim::SimWorld& world) {
  std::vector<MapPicture::Outline> out;
  for (const sim::Footprint& f : world.scene().footprints()) {
    if (f.z0 >= world.base_model().height_mm) continue;
    MapPicture::Outline o;
    o.blue = world.world().obstacles[f.obstacle].floor_coloured;
    if (f.circle) {
      for (int k = 0; k < 24; ++k) {
        const double a = 2 * kPi * k / 24;
        o.points_mm.emplace_back(f.cx + f.radius * std::cos(a), f.cy + f.radius * std::sin(a));
      }
    } else {
      o.points_mm = rect_corners(f.rect);
    }
    out.push_back(std::move(o));
  }
  return out;
}

// Top view: obstacles, the true path (green) and the odometry path (red), collisions.
void write_trajectory(const sim::SimWorld& world, const std::vector<TrajectoryPoint>& path,
                      const NavigationResult& nav_result, const std::string& file) {
  double x0 = 1e18, x1 = -1e18, y0 = 1e18, y1 = -1e18;
  auto grow = [&](double x, double y) {
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  };
  for (const sim::Footprint& f : world.scene().footprints()) {
    const sim::FootprintBounds b = sim::bounds(f);
    grow(b.cx - b.half_x, b.cy - b.half_y);
    grow(b.cx + b.half_x, b.cy + b.half_y);
  }
  for (const TrajectoryPoint& p : path) {
    grow(p.x_mm, p.y_mm);
    grow(p.odo_x_mm, p.odo_y_mm);
  }
  if (nav_result.enabled) grow(nav_result.goal.x_mm, nav_result.goal.y_mm);
  grow(x0 - 300, y0 - 300);
  grow(x1 + 300, y1 + 300);
  constexpr int kSize = 800;
  const double scale = kSize / std::max(x1 - x0, y1 - y0);
  const int w = static_cast<int>((x1 - x0) * scale) + 1,
            h = static_cast<int>((y1 - y0) * scale) + 60;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(245, 245, 245));
  auto px = [&](double x, double y) {  // world y up on the picture
    return cv::Point(static_cast<int>((x - x0) * scale), static_cast<int>((y1 - y) * scale) + 60);
  };
  auto corners = [&](const sim::FloorRect& r) {
    std::vector<cv::Point> pts;
    for (const auto& [x, y] : rect_corners(r)) pts.push_back(px(x, y));
    return pts;
  };
  for (const sim::FloorRect& r : [&] {
         std::vector<sim::FloorRect> v;
         for (const sim::Patch& p : world.scene().patches()) v.push_back(p.rect);
         return v;
       }()) {
    const std::vector<cv::Point> pts = corners(r);
    cv::polylines(img, pts, true, cv::Scalar(190, 190, 150), 1, cv::LINE_AA);
  }
  for (const sim::Footprint& f : world.scene().footprints()) {
    const sim::Obstacle& o = world.world().obstacles[f.obstacle];
    const cv::Scalar colour = o.kind == sim::ObstacleKind::kDitch ? cv::Scalar(60, 90, 120)
                              : o.floor_coloured                  ? cv::Scalar(120, 160, 200)
                                                                  : cv::Scalar(90, 90, 90);
    if (f.circle) {
      cv::circle(img, px(f.cx, f.cy), std::max(1, static_cast<int>(f.radius * scale)), colour,
                 cv::FILLED, cv::LINE_AA);
    } else {
      const sim::FloorRect& r = f.rect;
      const std::vector<cv::Point> pts = corners(r);
      cv::fillConvexPoly(img, pts, colour, cv::LINE_AA);
    }
  }
  for (const sim::Obstacle& o : world.world().obstacles) {
    if (o.kind == sim::ObstacleKind::kBall && o.speed_mm_s > 0) {
      cv::line(img, px(o.x_mm, o.y_mm), px(o.to_x_mm, o.to_y_mm), cv::Scalar(40, 200, 230), 1,
               cv::LINE_AA);
    }
  }
  for (std::size_t i = 1; i < path.size(); ++i) {
    cv::line(img, px(path[i - 1].odo_x_mm, path[i - 1].odo_y_mm),
             px(path[i].odo_x_mm, path[i].odo_y_mm), cv::Scalar(40, 40, 220), 1, cv::LINE_AA);
    cv::line(img, px(path[i - 1].x_mm, path[i - 1].y_mm), px(path[i].x_mm, path[i].y_mm),
             cv::Scalar(30, 160, 30), 2, cv::LINE_AA);
  }
  if (!path.empty()) {
    cv::circle(img, px(path.front().x_mm, path.front().y_mm), 5, cv::Scalar(30, 160, 30),
               cv::FILLED);
    const sim::BaseState& b = world.base();
    const sim::BaseModel& m = world.base_model();
    const sim::FloorRect r = sim::make_rect(b.x_mm, b.y_mm, b.yaw_rad, m.length_mm, m.width_mm);
    const std::vector<cv::Point> pts = corners(r);
    cv::polylines(img, pts, true, cv::Scalar(30, 160, 30), 2, cv::LINE_AA);
  }
  if (nav_result.enabled) {
    for (std::size_t i = 1; i < nav_result.planned.size(); ++i) {
      cv::line(img, px(nav_result.planned[i - 1].x_mm, nav_result.planned[i - 1].y_mm),
               px(nav_result.planned[i].x_mm, nav_result.planned[i].y_mm), cv::Scalar(200, 120, 0),
               1, cv::LINE_AA);
    }
    for (const auto& [gx, gy] : nav_result.goals) {
      cv::drawMarker(img, px(gx, gy), cv::Scalar(200, 120, 0), cv::MARKER_DIAMOND, 8, 1);
    }
    cv::drawMarker(img, px(nav_result.goal.x_mm, nav_result.goal.y_mm), cv::Scalar(200, 0, 200),
                   cv::MARKER_STAR, 18, 2);
  }
  for (const sim::CollisionEvent& e : world.collision_events()) {
    const cv::Point c = px(e.x_mm, e.y_mm);
    cv::drawMarker(img, c, cv::Scalar(0, 0, 255), cv::MARKER_TILTED_CROSS, 14, 2);
  }
  cv::rectangle(img, cv::Point(0, 0), cv::Point(w, 58), cv::Scalar(255, 255, 255), cv::FILLED);
  std::string title = world.world().name + ": true path (green), ";
  title += nav_result.enabled ? "planner's pose (red), goal (star), last plan (blue)"
                              : "odometry from encoders (red)";
  if (nav_result.enabled && !nav_result.outcome.empty()) title += ": " + nav_result.outcome;
  cv::putText(img, title, cv::Point(6, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  cv::putText(img,
              "grey obstacle, tan floor-coloured, brown ditch, outline floor patch, x collision; "
              "bar 1 m",
              cv::Point(6, 42), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60), 1,
              cv::LINE_AA);
  cv::line(img, cv::Point(w - 10 - static_cast<int>(1000 * scale), 50), cv::Point(w - 10, 50),
           cv::Scalar(0, 0, 0), 2);
  if (!cv::imwrite(file, img)) throw std::runtime_error("cannot write " + file);
}

struct Session {
  RobotConfig config;
  sim::BaseModel base;
  core::ManualClock clock{0};
  core::MonotonicClock timing;
  SwitchCamera camera;
  std::unique_ptr<PerceptionPipeline> pipeline;
  std::string out;
  std::uint32_t ground_points = 16;
  std::uint32_t obstacle_points = 32;
  FeatureChoice ground_features = FeatureChoice::kUniform;
  GroundTest ground_test;
  bool quiet = false;
  bool tty = false;
  bool trial_drive_log = false;               // --trial K: the drive writes trialNNN_drive.csv
  nav::PlannerConfig planner;                 // from the robot file (sim_navigation.hpp)
  std::vector<nav::RangerPlacement> rangers;  // the planner's view of the rangers
};

// The grid at the end of a run, as users take it away: ROS map_server PGM + YAML, the
// OccupancyGrid-style int8 array (-1 unknown, 0..100) as a raw file, and a PNG with the
// robot, its camera's field of view and the sonar cones (host/app/map_files.hpp).
// The local grid at the end of a run: <prefix>map.png, and with ros_files also the ROS
// map_server files and the raw int8 array (a single world's report; trials write the PNG).
void write_map_report(const Session& s, const sim::SimWorld& world,
                      const pipeline::GridSnapshot& snap,
                      const std::vector<hal::RangeReading>& ranges, TrialResult& r,
                      const std::string& prefix, bool ros_files) {
  const std::span<const std::int8_t> cells(
      snap.cells.data(),
      static_cast<std::size_t>(snap.info.width) * static_cast<std::size_t>(snap.info.height));
  const int occupied_percent =
      static_cast<int>(std::lround(s.config.grid.occupied_probability * 100.0));
  if (ros_files) {
    for (const fs::path& p : write_ros_map(fs::path(s.out) / "map", cells, snap.info,
                                           MapFileOptions{.occupied_percent = occupied_percent})) {
      r.images.push_back(p.filename().string());
    }
  }
  if (ros_files) {
    const std::string raw = (fs::path(s.out) / "map_occupancy.int8").string();
    std::ofstream f(raw, std::ios::binary);
    f.write(reinterpret_cast<const char*>(cells.data()),
            static_cast<std::streamsize>(cells.size()));
    if (!f) throw std::runtime_error("cannot write " + raw + ": check that the folder is writable");
    r.images.push_back("map_occupancy.int8");
  }
  MapPicture pic;
  pic.robot = snap.pose;
  pic.robot_length_mm = s.config.base.length_mm;
  pic.robot_width_mm = s.config.base.width_mm;
  const sim::CameraModel cam = sim_camera_model(s.config);
  pic.has_camera = true;
  pic.camera_x_mm = cam.x_mm;
  pic.camera_y_mm = cam.y_mm;
  pic.camera_yaw_rad = cam.yaw_deg * kPi / 180.0;
  pic.camera_hfov_rad = 2.0 * std::atan2(cam.width / 2.0, cam.fx);
  pic.camera_range_mm = s.config.grid.trusted_range_mm;
  for (const RangerConfig& rc : s.config.rangers.sensors) {
    mapping::RangerGeometry g;
    g.x_mm = rc.x_mm;
    g.y_mm = rc.y_mm;
    g.yaw_rad = rc.yaw_deg * kPi / 180.0;
    g.beam_width_rad = rc.beam_width_deg * kPi / 180.0;
    g.min_mm = rc.min_mm;
    g.max_mm = rc.max_mm;
    pic.rangers.push_back(g);
  }
  pic.ranges = ranges;
  pic.outlines = true_outlines(world);
  char caption[160];
  std::snprintf(caption, sizeof caption,
                "grid at frame %u (%d x %d): robot, camera, sonars; true obstacles red "
                "(floor-coloured blue)",
                snap.frame_sequence, snap.info.width, snap.info.height);
  pic.caption = caption;
  write_grid_png(fs::path(s.out) / (prefix + "map.png"), cells, snap.info, pic);
  r.images.push_back(prefix + "map.png");
}

// The pose the planner and the grid stage get: dead reckoning from the encoders' travel
// (SimWorld's odometry, which carries the encoders' scale error and the tracks' slip),
// corrected by the planner's slip estimate, with the heading from the IMU's yaw (offset to
// the start). What a robot without external localisation has. The simulated IMU's yaw
// drifts at the gyro's z bias (up to 3 mrad/s in the random trials, 5 degrees in a 30 s
// drive). Tried and dropped (session 22): the gyro bias the slip estimator finds (the third
// unknown of its eq. 11 yaw row) integrated and taken off the IMU's yaw. On `scripts/trials
// --seed 1` the pose error at the drive's end fell (median 63.2 -> 34.6 mm, 90th percentile
// 110 -> 70 mm over the 99 drives), but 88 of 99 goals were reached with collision runs 0, 31
// and 94, against 93 of 99 and trial 0 (not looked into).
class DeadReckoning {
 public:
  explicit DeadReckoning(const sim::SimWorld& w)
      : pose_{w.base().x_mm, w.base().y_mm, w.base().yaw_rad},
        last_odo_(w.odometry()),
        start_yaw_(w.base().yaw_rad) {}
  void update(const sim::OdometryPose& odo, const std::optional<hal::ImuSample>& imu,
              double slip_left, double slip_right) noexcept {
    const double dx = odo.x_mm - last_odo_.x_mm, dy = odo.y_mm - last_odo_.y_mm;
    // Signed travel along the odometry's own heading.
    const double ds = dx * std::cos(odo.yaw_rad) + dy * std::sin(odo.yaw_rad);
    const double dth_odo = std::remainder(odo.yaw_rad - last_odo_.yaw_rad, 2 * kPi);
    last_odo_ = odo;
    double yaw = std::remainder(pose_.yaw_rad + dth_odo, 2 * kPi);
    if (imu && imu->attitude_valid) {
      const double imu_yaw = imu->yaw_mrad / 1000.0;
      if (!have_imu_yaw0_) {
        imu_yaw0_ = imu_yaw;
        have_imu_yaw0_ = true;
      }
      yaw = std::remainder(start_yaw_ + imu_yaw - imu_yaw0_, 2 * kPi);
    }
    const double ground = ds * (1.0 - 0.5 * (slip_left + slip_right));
    const double mid = pose_.yaw_rad + std::remainder(yaw - pose_.yaw_rad, 2 * kPi) / 2;
    pose_.x_mm += ground * std::cos(mid);
    pose_.y_mm += ground * std::sin(mid);
    pose_.yaw_rad = yaw;
  }
  [[nodiscard]] const nav::Pose& pose() const noexcept { return pose_; }

 private:
  nav::Pose pose_;
  sim::OdometryPose last_odo_;
  double start_yaw_;
  double imu_yaw0_ = 0.0;       // the IMU's yaw at the first sample (a plain pair, not an
  bool have_imu_yaw0_ = false;  // optional: GCC 12 -O3 warns maybe-uninitialized on it)
};

// The scripted stick at time t_s: (0, 0) after the script's end.
std::array<double, 2> joystick_at(const std::vector<sim::JoystickStep>& script, double t_s) {
  double t = 0;
  for (const sim::JoystickStep& j : script) {
    if (t_s < t + j.duration_s) return {j.jx, j.jy};
    t += j.duration_s;
  }
  return {0.0, 0.0};
}

double joystick_duration_s(const std::vector<sim::JoystickStep>& script) {
  double t = 0;
  for (const sim::JoystickStep& j : script) t += j.duration_s;
  return t;
}

// One world: frames camera periods (or views view_interval_ns apart), lockstep. A world
// with a goal or a joystick script is driven by the planner, which reads the grid stage's
// newest map each frame; the run then ends early, once the robot has stopped at the goal.
// What a run writes besides its overlays: nothing, its trajectory picture (a trial's drive,
// as <image_prefix>trajectory.png), or the whole report of a single world (trajectory.png,
// the local and the world map).
enum class RunReport : std::uint8_t { kNone, kTrajectory, kFull };

TrialResult run_world(Session& s, const sim::World& world, std::uint64_t frames,
                      core::Nanos step_ns, std::uint32_t overlays, const std::string& image_prefix,
                      RunReport report, const char* progress_label) {
  const bool trajectory = report == RunReport::kFull;
  const bool keep_frame_scores = report == RunReport::kNone;  // a trial's views (a few frames)
  sim::SimWorld sim_world(world, s.base, s.clock);
  s.pipeline->reset_world_state();  // each run starts knowing nothing of its world
  Drivers d = make_drivers(s.config, s.clock, {.pace_camera = true, .sim_world = &sim_world});
  auto* camera = dynamic_cast<sim::SimCamera*>(d.camera.get());
  s.camera.set(camera);
  if (const core::Status st = d.camera->start(); !st.ok()) {
    throw std::runtime_error(std::string("simulated camera did not start: ") + st.error().message);
  }
  const CameraExposure& e = s.config.camera.exposure;
  (void)d.camera->set_controls(
      {e.auto_exposure, e.exposure_100us, e.auto_white_balance, e.white_balance_k, e.gain});
  if (!d.motors->enable().ok()) throw std::runtime_error("simulated motors did not enable");

  const std::vector<sim::PathSegment> path =
      world.path.empty() ? sim::default_path(s.base.track_width_mm) : world.path;
  TrialResult r;
  r.world = world.name;
  r.seed = world.seed;
  Digest digest;
  std::vector<hal::RangeReading> ranges(d.rangers ? d.rangers->count() : 0);
  const pipeline::SeedLane seed_lane(seed_lane_config(s.config));
  std::vector<vision::ImagePoint> ground_points;
  ground_points.reserve(s.ground_points);
  SimGroundFeatures features(camera->model(), static_cast<int>(s.config.decimation()),
                             s.ground_points, s.ground_features, world.seed * 2654435761ULL + 1,
                             s.ground_test, s.obstacle_points);
  std::vector<mapping::FeaturePoint> obstacle_points;
  obstacle_points.reserve(s.obstacle_points);
  std::vector<TrajectoryPoint> trail;
  trail.reserve(frames + 1);
  trail.push_back({sim_world.base().x_mm, sim_world.base().y_mm, sim_world.odometry().x_mm,
                   sim_world.odometry().y_mm});
  const int width = static_cast<int>(s.config.camera.width),
            height = static_cast<int>(s.config.camera.height);
  const int factor = static_cast<int>(s.config.decimation());

  // Navigation: the planner (start-up allocation here), the pose it drives on, the map.
  const bool planned =
      (world.goal.has_value() || !world.joystick.empty()) && s.pipeline->has_grid();
  NavigationResult& nr = r.navigation;
  std::optional<nav::Planner> planner;
  std::optional<TrueMap> truth_map;
  if (planned) {
    planner.emplace(s.planner);
    nr.enabled = true;
    nr.joystick = !world.joystick.empty();
    if (world.goal) {
      nr.goal = *world.goal;
      truth_map = true_map(sim_world, s.planner.cell_mm);
      nr.shortest_mm = shortest_path_mm(
          *truth_map, s.planner, {sim_world.base().x_mm, sim_world.base().y_mm, 0.0}, nr.goal);
    }
  }
  DeadReckoning dead_reckoning(sim_world);
  // The planner's cycles as CSV (drive.csv, or trialNNN_drive.csv for a trial looked into
  // alone), to plot or read when a drive goes wrong: the truth, the pose the planner drove
  // on, its command and why it stopped. Written as the run goes.
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> drive_log(nullptr, &std::fclose);
  if (planner &&
      (report == RunReport::kFull || (report == RunReport::kTrajectory && s.trial_drive_log))) {
    const std::string file =
        (fs::path(s.out) /
         ((report == RunReport::kFull ? std::string() : image_prefix) + "drive.csv"))
            .string();
    drive_log.reset(std::fopen(file.c_str(), "w"));
    if (!drive_log) throw std::runtime_error("cannot write " + file);
    std::fputs(
        "t_s,true_x_mm,true_y_mm,true_yaw_deg,pose_x_mm,pose_y_mm,pose_yaw_deg,goal_x_mm,"
        "goal_y_mm,left_mm_s,right_mm_s,speed_mm_s,heading_deg,free_ahead_mm,stop,path_points,"
        "sweep_overrides,collisions\n",
        drive_log.get());
  }
  // A world map for the whole run (the local grid covers only the robot's surroundings):
  // the room's extent plus 2 m, at twice the local cell, fed from the local grid every few
  // frames before its cells scroll out (mapping/world_map.hpp). Report runs only.
  std::optional<mapping::WorldMap> world_map;
  if (trajectory && s.pipeline->has_grid()) {
    const TrueMap extent = true_map(sim_world, 500.0);
    mapping::WorldMapConfig wc;
    wc.cell_mm = 2 * static_cast<std::int32_t>(s.config.grid.cell_mm);
    wc.origin_x_mm = extent.origin_x_mm - 1000.0;
    wc.origin_y_mm = extent.origin_y_mm - 1000.0;
    wc.width_cells = static_cast<std::int32_t>((extent.width * 500.0 + 2000.0) / wc.cell_mm) + 1;
    wc.height_cells = static_cast<std::int32_t>((extent.height * 500.0 + 2000.0) / wc.cell_mm) + 1;
    world_map.emplace(wc, s.pipeline->grid()->grid());
  }
  auto grid_read = std::make_unique<core::LatestValue<pipeline::GridSnapshot>::Read>();
  std::uint64_t grid_cursor = 0;
  bool have_map = false;
  hal::MotorCommand command{};
  std::array<std::uint64_t, nav::kStopReasons> stop_cycles{};
  std::uint64_t stopped_at_goal = 0;
  const double joystick_end_s = joystick_duration_s(world.joystick);
  bool ended = false;

  auto t_print = std::chrono::steady_clock::now();
  for (std::uint64_t i = 0; i < frames && !ended; ++i) {
    if (planner) {
      (void)d.motors->set_velocity(command);
    } else {
      double left = 0, right = 0;
      sim::path_command(path, sim_world.time_s(), left, right);
      (void)d.motors->set_velocity({static_cast<std::int32_t>(std::lround(left)),
                                    static_cast<std::int32_t>(std::lround(right))});
    }
    const double x_before = sim_world.base().x_mm, y_before = sim_world.base().y_mm;
    sim_world.step(step_ns);
    r.distance_mm += std::hypot(sim_world.base().x_mm - x_before, sim_world.base().y_mm - y_before);
    const bool ranges_ok = d.rangers && d.rangers->read(ranges).ok();
    if (ranges_ok) {
      for (const hal::RangeReading& rr : ranges) {
        digest.add_value(rr.range_mm);
        digest.add_value(rr.status);
        if (rr.status == hal::RangeStatus::kValid) ++r.sonar_valid;
        if (rr.status == hal::RangeStatus::kNoEcho) ++r.sonar_no_echo;
      }
    }
    std::optional<hal::ImuSample> imu_sample;
    if (d.imu) {
      if (const core::Result<hal::ImuSample> imu = d.imu->read(); imu.ok()) {
        ++r.imu_samples;
        digest.add_value(imu.value().gyro_mrad_s);
        digest.add_value(imu.value().accel_mm_s2);
        digest.add_value(imu.value().yaw_mrad);
        imu_sample = imu.value();
      }
    }
    const double slip_l = planner ? planner->slip().slip_left() : 0.0;
    const double slip_r = planner ? planner->slip().slip_right() : 0.0;
    dead_reckoning.update(sim_world.odometry(), imu_sample, slip_l, slip_r);
    const nav::Pose pose = dead_reckoning.pose();
    // The sensor lane, in lockstep: sonar base line (HMMR eq. 1-2), safe-region switch,
    // ground points (the last frame's features, tracked to where the camera sees them now),
    // published for the segment stage of the frame captured next; the pose, the ranges and
    // the obstacle features (tracked and triangulated the same way) for the grid stage.
    if (s.ground_points > 0) {
      features.track(sim_world.scene(), sim_world.base().x_mm, sim_world.base().y_mm,
                     sim_world.base().yaw_rad, ground_points);
    }
    if (s.obstacle_points > 0) {
      features.track_obstacles(sim_world.scene(), sim_world.base().x_mm, sim_world.base().y_mm,
                               sim_world.base().yaw_rad, obstacle_points);
      pipeline::FeatureState fs;
      fs.count = static_cast<std::uint32_t>(std::min(obstacle_points.size(), fs.points.size()));
      std::copy_n(obstacle_points.begin(), fs.count, fs.points.begin());
      fs.stamp_ns = s.clock.now_ns();
      s.pipeline->feature_channel().publish(fs);
    }
    s.pipeline->seed_channel().publish(
        seed_lane.compute(ranges, imu_sample ? &*imu_sample : nullptr, ground_points,
                          s.clock.now_ns(), obstacle_points));
    s.pipeline->pose_channel().publish(
        {mapping::Pose2D{pose.x_mm, pose.y_mm, pose.yaw_rad}, s.clock.now_ns()});
    if (ranges_ok) {
      pipeline::RangeState rs;
      rs.count = static_cast<std::uint32_t>(std::min(ranges.size(), rs.readings.size()));
      std::copy_n(ranges.begin(), rs.count, rs.readings.begin());
      rs.stamp_ns = s.clock.now_ns();
      s.pipeline->range_channel().publish(rs);
    }
    if (s.pipeline->step_once()) {
      if (world_map && i % 5 == 0) world_map->merge(s.pipeline->grid()->grid());
      const pipeline::FrameRecord* f = s.pipeline->last_frame();
      const sim::GroundTruth* t = camera->truth(f->info.sequence);
      ++r.frames;
      digest.add(f->raw.data(), f->raw.size());
      if (t != nullptr) {
        digest.add(t->labels.data(), t->labels.size());
        digest.add(t->depth_mm.data(), t->depth_mm.size() * sizeof(std::uint16_t));
        // Frames without a floor model count too (their mask is empty), so a failure to
        // segment is never left out of the figures.
        SegmentationScore one;
        score_frame(*f, *t, width, factor, one);
        r.segmentation.add(one);
        if (keep_frame_scores) r.segmentation_by_frame.push_back(one);
        if (s.ground_points > 0 || s.obstacle_points > 0)
          features.select(f->plane(pipeline::FrameRecord::Plane::kY), *t);
        const std::uint64_t k = r.frames - 1;
        const bool save = overlays > 0 && (k * overlays) / frames != ((k + 1) * overlays) / frames;
        if (save) {
          char name[64];
          // A trial's drive names its overlays trialNNN_driveFFFF.png.
          std::snprintf(name, sizeof name, "%s%s%04llu.png", image_prefix.c_str(),
                        report == RunReport::kTrajectory ? "drive" : "",
                        static_cast<unsigned long long>(k));
          char caption[160];
          std::snprintf(caption, sizeof caption, "%s  frame %llu  t %.2f s  %s", world.name.c_str(),
                        static_cast<unsigned long long>(k), sim_world.time_s(),
                        f->floor_valid ? "" : "(segmentation had no floor model)");
          write_overlay(*f, *t, width, height, (fs::path(s.out) / name).string(), caption);
          r.images.push_back(name);
        }
      }
    }
    if (planner) {
      if (s.pipeline->grid_channel().read(*grid_read, grid_cursor)) have_map = true;
      const pipeline::GridSnapshot& snap = grid_read->value;
      const nav::LocalMap map{
          std::span<const std::int8_t>(snap.cells.data(),
                                       static_cast<std::size_t>(snap.info.width) *
                                           static_cast<std::size_t>(snap.info.height)),
          snap.info.width,
          snap.info.height,
          static_cast<double>(snap.info.cell_mm),
          snap.info.origin_x_mm,
          snap.info.origin_y_mm};
      nav::PlannerInput in;
      in.map = have_map ? &map : nullptr;
      in.map_stamp_ns = snap.frame_stamp_ns;
      in.pose = pose;
      if (ranges_ok) in.ranges = ranges;
      in.rangers = s.rangers;
      if (nr.joystick) {
        in.mode = nav::ControlMode::kJoystick;
        in.joystick = joystick_at(world.joystick, sim_world.time_s());
      } else {
        in.goal = nav::Pose{nr.goal.x_mm, nr.goal.y_mm, 0.0};
      }
      if (imu_sample) in.imu_yaw_rate_rad_s = imu_sample->gyro_mrad_s[2] / 1000.0;
      if (const core::Result<hal::MotorState> ms = d.motors->state(); ms.ok()) {
        in.measured_tracks = nav::TrackSpeeds{static_cast<double>(ms.value().velocity_mm_s[0]),
                                              static_cast<double>(ms.value().velocity_mm_s[1])};
      }
      in.now_ns = s.clock.now_ns();
      const nav::PlannerOutput out = planner->step(in);
      command = out.command;
      if (drive_log) {
        const sim::BaseState& b = sim_world.base();
        std::fprintf(
            drive_log.get(),
            "%.3f,%.1f,%.1f,%.2f,%.1f,%.1f,%.2f,%.1f,%.1f,%d,%d,%.1f,%.2f,%.0f,\"%s\",%zu,%zu,"
            "%llu\n",
            sim_world.time_s(), b.x_mm, b.y_mm, b.yaw_rad * 180.0 / kPi, pose.x_mm, pose.y_mm,
            pose.yaw_rad * 180.0 / kPi, out.goal ? out.goal->x_mm : 0.0,
            out.goal ? out.goal->y_mm : 0.0, out.command.left_mm_s, out.command.right_mm_s,
            out.speed_mm_s, out.heading_rad * 180.0 / kPi, out.free_ahead_mm,
            nav::to_string(out.stop), out.path.size(), planner->sweep_overrides(),
            static_cast<unsigned long long>(sim_world.collision_count()));
      }
      digest.add_value(command);
      ++stop_cycles[std::min<std::size_t>(static_cast<std::size_t>(out.stop),
                                          stop_cycles.size() - 1)];
      nr.planned.assign(out.path.begin(), out.path.end());
      if (nr.joystick && out.goal &&
          (nr.goals.empty() || std::hypot(nr.goals.back().first - out.goal->x_mm,
                                          nr.goals.back().second - out.goal->y_mm) > 1.0)) {
        nr.goals.emplace_back(out.goal->x_mm, out.goal->y_mm);
        nr.goal = {out.goal->x_mm, out.goal->y_mm};
      }
      // The run ends once the robot has stood at the goal for half a second (goal mode),
      // or half a second after the stick script ends (joystick mode).
      const bool at_rest = std::fabs(sim_world.base().track_mm_s[0]) < 1.0 &&
                           std::fabs(sim_world.base().track_mm_s[1]) < 1.0;
      if (!nr.joystick && out.goal_reached && at_rest) {
        if (++stopped_at_goal * static_cast<std::uint64_t>(step_ns) >= core::kNanosPerSecond / 2) {
          ended = true;
        }
      } else {
        stopped_at_goal = 0;
      }
      if (nr.joystick && sim_world.time_s() > joystick_end_s + 0.5 && at_rest) ended = true;
    }
    trail.push_back({sim_world.base().x_mm, sim_world.base().y_mm, pose.x_mm, pose.y_mm});
    if (!s.quiet && progress_label != nullptr) {
      const auto now = std::chrono::steady_clock::now();
      if (now - t_print > std::chrono::milliseconds(s.tty ? 200 : 2000) || i + 1 == frames ||
          ended) {
        t_print = now;
        std::fprintf(stderr, "%sgroundeye sim: %s frame %llu/%llu, t %.1f s, %llu collisions%s",
                     s.tty ? "\r" : "", progress_label, static_cast<unsigned long long>(i + 1),
                     static_cast<unsigned long long>(frames), sim_world.time_s(),
                     static_cast<unsigned long long>(sim_world.collision_count()),
                     s.tty ? "   " : "\n");
      }
    }
  }
  if (!s.quiet && progress_label != nullptr && s.tty) std::fprintf(stderr, "\n");
  stop_motors(d.motors.get());
  d.camera->stop();
  s.camera.set(nullptr);
  const sim::BaseState& b = sim_world.base();
  digest.add_value(b.x_mm);
  digest.add_value(b.y_mm);
  digest.add_value(b.yaw_rad);
  digest.add_value(b.encoder_counts);
  r.collisions = sim_world.collision_count();
  r.events.assign(sim_world.collision_events().begin(), sim_world.collision_events().end());
  r.final_x_mm = b.x_mm;
  r.final_y_mm = b.y_mm;
  r.final_yaw_deg = b.yaw_rad * 180.0 / kPi;
  r.odometry_error_mm =
      std::hypot(sim_world.odometry().x_mm - b.x_mm, sim_world.odometry().y_mm - b.y_mm);
  if (nr.enabled) {
    nr.collisions = r.collisions;
    nr.time_s = sim_world.time_s();
    nr.path_mm = r.distance_mm;
    nr.goal_error_mm = std::hypot(nr.goal.x_mm - b.x_mm, nr.goal.y_mm - b.y_mm);
    nr.pose_error_mm =
        std::hypot(dead_reckoning.pose().x_mm - b.x_mm, dead_reckoning.pose().y_mm - b.y_mm);
    nr.slip_left = planner->slip().slip_left();
    nr.slip_right = planner->slip().slip_right();
    for (std::size_t k = 0; k < stop_cycles.size(); ++k) {
      if (stop_cycles[k] > 0) {
        nr.stops.emplace_back(nav::to_string(static_cast<nav::StopReason>(k)), stop_cycles[k]);
      }
    }
    // Reached: the planner stopped at the goal, and the robot truly stands within the goal
    // tolerance plus the dead reckoning's drift allowance (kGoalSlackMm: the planner drives
    // on its own pose estimate, not on the simulator's truth).
    constexpr double kGoalSlackMm = 150.0;
    if (r.collisions > 0) {
      nr.outcome = "collision";
    } else if (nr.joystick) {
      nr.outcome = "joystick script done";
    } else if (ended && nr.goal_error_mm <= s.planner.goal_tolerance_mm + kGoalSlackMm) {
      nr.outcome = "reached";
      nr.reached = true;
    } else if (ended) {
      nr.outcome = "stopped short of the goal (pose drift)";
    } else if (!nr.shortest_mm) {
      nr.outcome = "no path exists";
    } else {
      const nav::StopReason last =
          stop_cycles[static_cast<std::size_t>(nav::StopReason::kNoPath)] > 0
              ? nav::StopReason::kNoPath
              : nav::StopReason::kNone;
      nr.outcome = last == nav::StopReason::kNoPath ? "timeout (the planner found no path at times)"
                                                    : "timeout";
    }
  }
  r.digest = digest.hex();
  if (report == RunReport::kTrajectory) {
    const std::string name = image_prefix + "trajectory.png";
    write_trajectory(sim_world, trail, nr, (fs::path(s.out) / name).string());
    r.images.push_back(name);
    if (s.pipeline->has_grid() &&
        (s.pipeline->grid_channel().read(*grid_read, grid_cursor) || have_map)) {
      write_map_report(s, sim_world, grid_read->value, ranges, r, image_prefix, false);
    }
  }
  if (trajectory) {
    write_trajectory(sim_world, trail, nr, (fs::path(s.out) / "trajectory.png").string());
    r.images.push_back("trajectory.png");
    if (s.pipeline->has_grid() &&
        (s.pipeline->grid_channel().read(*grid_read, grid_cursor) || have_map)) {
      write_map_report(s, sim_world, grid_read->value, ranges, r, "", true);
    }
    if (world_map) {
      world_map->merge(s.pipeline->grid()->grid());
      const mapping::GridInfo wi = world_map->info();
      std::vector<std::int8_t> cells(static_cast<std::size_t>(wi.width) *
                                     static_cast<std::size_t>(wi.height));
      mapping::GridInfo info;
      world_map->export_occupancy(cells, info);
      const int occupied_percent =
          static_cast<int>(std::lround(s.config.grid.occupied_probability * 100.0));
      for (const fs::path& p :
           write_ros_map(fs::path(s.out) / "world_map", cells, info,
                         MapFileOptions{.occupied_percent = occupied_percent})) {
        r.images.push_back(p.filename().string());
      }
      MapPicture pic;
      pic.robot = {dead_reckoning.pose().x_mm, dead_reckoning.pose().y_mm,
                   dead_reckoning.pose().yaw_rad};
      pic.robot_length_mm = s.config.base.length_mm;
      pic.robot_width_mm = s.config.base.width_mm;
      pic.caption = "world map of the whole run (" + std::to_string(info.width) + " x " +
                    std::to_string(info.height) + " cells of " + std::to_string(info.cell_mm) +
                    " mm), fed from the local grid";
      write_grid_png(fs::path(s.out) / "world_map.png", cells, info, pic, 4);
      r.images.push_back("world_map.png");
    }
  }
  return r;
}

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
    } else {
      o += c;
    }
  }
  return o + "\"";
}

std::string json_segmentation(const SegmentationScore& s) {
  auto ratio = [](std::uint64_t a, std::uint64_t b) {
    return b == 0 ? 0.0 : static_cast<double>(a) / static_cast<double>(b);
  };
  std::ostringstream j;
  j.precision(6);
  j << "{\"pixel_accuracy\": " << ratio(s.correct, s.pixels)
    << ", \"obstacle_miss_rate\": " << ratio(s.obstacle_called_floor, s.obstacle)
    << ", \"false_obstacle_rate\": " << ratio(s.floor_called_obstacle, s.floor)
    << ", \"tanimoto_mean\": "
    << (s.frames == 0 ? 0.0 : s.tanimoto_sum / static_cast<double>(s.frames))
    << ", \"frames_tanimoto_ge_0_9\": " << ratio(s.frames_tanimoto_ge_0_9, s.frames)
    << ", \"frames\": " << s.frames << "}";
  return j.str();
}

std::string json_navigation(const NavigationResult& n) {
  std::ostringstream j;
  j.precision(7);
  j << "{\"mode\": " << (n.joystick ? "\"joystick\"" : "\"goal\"")
    << ", \"goal\": {\"x_mm\": " << n.goal.x_mm << ", \"y_mm\": " << n.goal.y_mm
    << "}, \"outcome\": " << json_string(n.outcome)
    << ", \"reached\": " << (n.reached ? "true" : "false") << ", \"collisions\": " << n.collisions
    << ", \"time_s\": " << n.time_s << ", \"path_mm\": " << n.path_mm;
  if (n.shortest_mm) {
    j << ", \"shortest_mm\": " << *n.shortest_mm
      << ", \"path_ratio\": " << (*n.shortest_mm > 0 ? n.path_mm / *n.shortest_mm : 0.0);
  }
  j << ", \"goal_error_mm\": " << n.goal_error_mm << ", \"pose_error_mm\": " << n.pose_error_mm
    << ", \"slip_estimate\": {\"left\": " << n.slip_left << ", \"right\": " << n.slip_right
    << "}, \"planner_cycles_by_stop_reason\": {";
  for (std::size_t i = 0; i < n.stops.size(); ++i) {
    j << (i ? ", " : "") << json_string(n.stops[i].first) << ": " << n.stops[i].second;
  }
  j << "}";
  if (n.segmentation.frames > 0) j << ", \"segmentation\": " << json_segmentation(n.segmentation);
  j << "}";
  return j.str();
}

std::string json_trial(const TrialResult& r, const std::string& indent) {
  std::ostringstream j;
  j.precision(8);
  j << "{\n"
    << indent << "  \"world\": " << json_string(r.world) << ",\n"
    << indent << "  \"seed\": " << r.seed << ",\n"
    << indent << "  \"frames\": " << r.frames << ",\n";
  if (!r.scenarios.empty()) {
    j << indent << "  \"scenarios\": [";
    for (std::size_t i = 0; i < r.scenarios.size(); ++i)
      j << (i ? ", " : "") << json_string(r.scenarios[i]);
    j << "],\n";
  }
  if (r.segmentation.frames > 0)
    j << indent << "  \"segmentation\": " << json_segmentation(r.segmentation) << ",\n";
  if (r.navigation.enabled)
    j << indent << "  \"navigation\": " << json_navigation(r.navigation) << ",\n";
  j << indent << "  \"collisions\": " << r.collisions << ",\n"
    << indent << "  \"collision_events\": [";
  for (std::size_t i = 0; i < r.events.size(); ++i) {
    j << (i ? ", " : "") << "{\"t_s\": " << static_cast<double>(r.events[i].stamp_ns) / 1e9
      << ", \"obstacle\": " << r.events[i].obstacle << ", \"x_mm\": " << r.events[i].x_mm
      << ", \"y_mm\": " << r.events[i].y_mm << "}";
  }
  j << "],\n"
    << indent << "  \"distance_mm\": " << r.distance_mm << ",\n"
    << indent << "  \"final_pose\": {\"x_mm\": " << r.final_x_mm << ", \"y_mm\": " << r.final_y_mm
    << ", \"yaw_deg\": " << r.final_yaw_deg << "},\n"
    << indent << "  \"odometry_error_mm\": " << r.odometry_error_mm << ",\n"
    << indent << "  \"sonar\": {\"valid\": " << r.sonar_valid
    << ", \"no_echo\": " << r.sonar_no_echo << "},\n"
    << indent << "  \"imu_samples\": " << r.imu_samples << ",\n"
    << indent << "  \"digest\": " << json_string(r.digest) << "\n"
    << indent << "}";
  return j.str();
}

const char* driving_note(const std::vector<TrialResult>& trials) {
  bool goal = false, joystick = false, path = false;
  for (const TrialResult& r : trials) {
    if (!r.navigation.enabled)
      path = true;
    else if (r.navigation.joystick)
      joystick = true;
    else
      goal = true;
  }
  if (goal && !path && !joystick) return kGoalNote;
  if (joystick && !path && !goal) return kJoystickNote;
  if (path && !goal && !joystick) return kScriptedPathNote;
  return "trials: 10 views on a scripted path for the segmentation figures, then a drive to a "
         "goal by the planner for the navigation figures";
}

void write_metrics(const Session& s, const std::string& world_name, std::uint64_t seed,
                   const std::vector<TrialResult>& trials, bool trial_mode, double wall_s,
                   const std::string& distance, const std::string& path) {
  std::ostringstream j;
  j.precision(8);
  SegmentationScore all;
  std::uint64_t frames = 0, collisions = 0;
  Digest digest;
  for (const TrialResult& r : trials) {
    all.add(r.segmentation);
    frames += r.frames;
    collisions += r.collisions;
    digest.add(r.digest.data(), r.digest.size());
  }
  j << "{\n  \"world\": " << json_string(world_name) << ",\n  \"seed\": " << seed
    << ",\n  \"version\": " << json_string(GE_VERSION)
    << ",\n  \"robot\": " << json_string(summary(s.config))
    << ",\n  \"driving\": " << json_string(driving_note(trials)) << ",\n  \"frames\": " << frames
    << ",\n";
  // Navigation summary (issue 8): over the runs the planner drove to a goal.
  std::uint64_t nav_runs = 0, nav_reached = 0, nav_collisions = 0;
  std::vector<double> ratios;
  SegmentationScore drives;
  for (const TrialResult& r : trials) {
    if (!r.navigation.enabled || r.navigation.joystick) continue;
    ++nav_runs;
    drives.add(r.navigation.segmentation);
    if (r.navigation.reached) ++nav_reached;
    nav_collisions += r.navigation.collisions;
    if (r.navigation.reached && r.navigation.shortest_mm && *r.navigation.shortest_mm > 0) {
      ratios.push_back(r.navigation.path_mm / *r.navigation.shortest_mm);
    }
  }
  if (nav_runs > 0) {
    std::sort(ratios.begin(), ratios.end());
    const double median =
        ratios.empty()
            ? 0.0
            : (ratios.size() % 2 ? ratios[ratios.size() / 2]
                                 : (ratios[ratios.size() / 2 - 1] + ratios[ratios.size() / 2]) / 2);
    j << "  \"navigation\": {\"runs\": " << nav_runs << ", \"goals_reached\": " << nav_reached
      << ", \"goals_reached_rate\": "
      << static_cast<double>(nav_reached) / static_cast<double>(nav_runs)
      << ", \"collisions\": " << nav_collisions << ", \"median_path_ratio\": " << median
      << ", \"path_ratio_over\": \"runs that reached their goal: distance driven / shortest "
         "collision-free path in the true map\"";
    if (drives.frames > 0)
      j << ", \"segmentation\": " << json_segmentation(drives)
        << ", \"segmentation_over\": \"every frame of those drives (the figures above the "
           "navigation summary are the trials' scripted views)\"";
    j << "},\n";
  }
  // A concern the pipeline does not have yet is absent (distance, navigation); segmentation
  // only when the segment stage produced floor models.
  if (all.frames > 0) j << "  \"segmentation\": " << json_segmentation(all) << ",\n";
  // Per scenario (trials only): the segmentation of the trials whose world contains it.
  std::vector<std::pair<std::string, SegmentationScore>> by_scenario;
  for (const TrialResult& r : trials) {
    for (const std::string& tag : r.scenarios) {
      auto it = std::find_if(by_scenario.begin(), by_scenario.end(),
                             [&](const auto& e) { return e.first == tag; });
      if (it == by_scenario.end()) it = by_scenario.insert(by_scenario.end(), {tag, {}});
      it->second.add(r.segmentation);
    }
  }
  // Per view (trials only): view k of every trial together. View 0 is the first frame the
  // pipeline sees in its room: no previous floor (HMMR eq. 5's recall) and no ground or
  // obstacle feature points yet (the motion lane needs a frame before), so it is segmented from
  // the safe region and the rangers alone.
  std::vector<SegmentationScore> by_view;
  for (const TrialResult& r : trials) {
    if (by_view.size() < r.segmentation_by_frame.size())
      by_view.resize(r.segmentation_by_frame.size());
    for (std::size_t k = 0; k < r.segmentation_by_frame.size(); ++k)
      by_view[k].add(r.segmentation_by_frame[k]);
  }
  if (trial_mode && all.frames > 0 && !by_view.empty()) {
    j << "  \"segmentation_by_view\": [\n";
    for (std::size_t k = 0; k < by_view.size(); ++k)
      j << "    " << json_segmentation(by_view[k]) << (k + 1 < by_view.size() ? ",\n" : "\n");
    j << "  ],\n";
  }
  if (trial_mode && all.frames > 0 && !by_scenario.empty()) {
    std::sort(by_scenario.begin(), by_scenario.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    j << "  \"segmentation_by_scenario\": {\n";
    for (std::size_t i = 0; i < by_scenario.size(); ++i) {
      j << "    " << json_string(by_scenario[i].first) << ": "
        << json_segmentation(by_scenario[i].second) << (i + 1 < by_scenario.size() ? ",\n" : "\n");
    }
    j << "  },\n";
  }
  if (!distance.empty()) j << "  \"distance\": " << distance << ",\n";
  j << "  \"timing\": {";
  bool first = true;
  for (const core::Stage* st : s.pipeline->runner().stages()) {
    const core::StageStatsSnapshot snap = st->stats().snapshot();
    j << (first ? "" : ", ") << json_string(st->name())
      << ": {\"median_us\": " << static_cast<double>(snap.median_ns) / 1000.0
      << ", \"p99_us\": " << static_cast<double>(snap.p99_ns) / 1000.0
      << ", \"frames\": " << snap.frames << "}";
    first = false;
  }
  j << "},\n  \"simulation\": {\"collisions\": " << collisions << ", \"wall_s\": " << wall_s
    << ", \"frames_per_s\": " << (wall_s > 0 ? static_cast<double>(frames) / wall_s : 0.0)
    << "},\n";
  if (trial_mode) {
    j << "  \"trials\": [\n";
    for (std::size_t i = 0; i < trials.size(); ++i) {
      j << "    " << json_trial(trials[i], "    ") << (i + 1 < trials.size() ? ",\n" : "\n");
    }
    j << "  ],\n";
  } else {
    j << "  \"run\": " << json_trial(trials.front(), "  ") << ",\n";
  }
  j << "  \"digest\": " << json_string(digest.hex()) << "\n}\n";
  std::ofstream f(path);
  f << j.str();
  if (!f) throw std::runtime_error("cannot write " + path + ": check that the folder is writable");
}

// --trial K: the room as <prefix>world.yaml (sim::world_yaml(): every key it uses, exact),
// for `groundeye sim -w` to rerun or edit it.
void write_trial_world(const Session& s, const sim::World& w, const std::string& prefix,
                       TrialResult& r) {
  const std::string name = prefix + "world.yaml";
  const std::string file = (fs::path(s.out) / name).string();
  std::ofstream f(file);
  f << "# groundeye sim --trial: " << w.name << (w.goal ? ", the drive to its goal" : ", its views")
    << "; rerun with: groundeye sim -w " << name << "\n"
    << (w.goal ? "# (from time 0: the trial's drive started after its 10 views, so lighting "
                 "changes and sensor noise fall differently and the outcome can differ)\n"
               : "# (driven along its path at the camera's rate, not as 10 views)\n")
    << sim::world_yaml(w);
  if (!f) throw std::runtime_error("cannot write " + file + ": check that the folder is writable");
  r.images.push_back(name);
}

int run_sim(const SimArgs& a) {
  Session s;
  s.config = load_config(a.config);
  // The simulator replaces every driver; say so when the robot file named others.
  std::string replaced;
  auto use_sim = [&](std::string& driver, const char* what) {
    // The MCU node's drivers stay: in the simulator they talk to the virtual MCU, which runs
    // the firmware on the simulated world (firmware/virtual/world_mcu.hpp).
    if (driver == "none" || driver == "sim" || driver == "mcu" || driver == "mcu_serial") return;
    replaced += (replaced.empty() ? "" : ", ") + std::string(what) + " " + driver;
    driver = "sim";
  };
  use_sim(s.config.camera.driver, "camera");
  use_sim(s.config.rangers.driver, "rangers");
  use_sim(s.config.imu.driver, "imu");
  use_sim(s.config.motors.driver, "motors");
  s.base = sim_base_model(s.config);
  s.out = a.out;
  s.quiet = a.quiet;
  s.ground_points = a.ground_points;
  s.obstacle_points = a.obstacle_points;
  s.ground_features =
      a.ground_features == "corners" ? FeatureChoice::kCorners : FeatureChoice::kUniform;
  s.ground_test.baseline_mm = a.ground_test_baseline_mm;
  s.tty = isatty(STDERR_FILENO) != 0;
  s.trial_drive_log = a.only_trial.has_value();
  s.planner = planner_config(s.config);
  s.rangers = ranger_placements(s.config);
  fs::create_directories(a.out);
  if (!a.quiet) {
    if (a.config.empty()) std::fprintf(stderr, "groundeye sim: robot: the built-in demo robot\n");
    if (!replaced.empty()) {
      std::fprintf(stderr, "groundeye sim: simulated drivers replace the robot file's (%s)\n",
                   replaced.c_str());
    }
    if (!s.config.camera.intrinsics) {
      std::fprintf(stderr,
                   "groundeye sim: the robot file has no camera intrinsics: simulating a 60 "
                   "degree pinhole\n");
    }
  }
  s.pipeline = std::make_unique<PerceptionPipeline>(s.config, s.camera, s.clock, s.timing,
                                                    PipelineOptions{});
  const core::Nanos period =
      core::kNanosPerSecond / std::max<std::uint32_t>(s.config.camera.fps, 1);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<TrialResult> results;
  std::string world_name;
  std::uint64_t seed = 0;
  if (a.only_trial && *a.only_trial >= a.trials) {
    throw ConfigError("--trial " + std::to_string(*a.only_trial) + ": there are only " +
                      std::to_string(a.trials) + " rooms (0 to " + std::to_string(a.trials - 1) +
                      "); give a K below --trials");
  }
  if (a.trials > 0) {
    // Lin et al. V.B: random rooms and textures, 10 consecutive views per trial.
    seed = a.seed.value_or(1);
    world_name = "random";
    const sim::TrialOptions opt;
    const auto interval = static_cast<core::Nanos>(opt.view_interval_s * core::kNanosPerSecond);
    for (std::uint32_t k = 0; k < a.trials; ++k) {
      if (a.only_trial && k != *a.only_trial) continue;
      const sim::World w = sim::random_world(seed, k, s.base, opt);
      char prefix[32];
      std::snprintf(prefix, sizeof prefix, "trial%03u_", k);
      // One view per room (the last); a room looked into alone (--trial K) writes
      // --overlays of its views, to see how its segmentation goes frame by frame.
      const std::uint32_t views_written = a.only_trial ? a.overlays : 1;
      results.push_back(run_world(s, w, opt.views, interval, views_written,
                                  std::string(prefix) + "view", RunReport::kNone, nullptr));
      results.back().scenarios = scenario_tags(w);
      if (a.only_trial && a.no_navigation) write_trial_world(s, w, prefix, results.back());
      if (!a.no_navigation) {
        // The same room, driven by the planner from the start to a goal 3-5 m ahead
        // (issue 8's trials), at the camera's rate; the segmentation figures stay those of
        // the 10 views above.
        sim::World drive = w;
        drive.path.clear();
        {
          core::ManualClock probe_clock;
          const sim::SimWorld probe(drive, s.base, probe_clock);
          drive.goal = choose_goal(drive, true_map(probe, s.planner.cell_mm), s.planner);
        }
        if (a.only_trial) {
          // The room as a world file, to rerun or edit the drive with -w.
          drive.duration_s = a.trial_seconds;
          write_trial_world(s, drive, prefix, results.back());
        }
        if (drive.goal) {
          const auto nav_frames = static_cast<std::uint64_t>(
              std::ceil(a.trial_seconds * core::kNanosPerSecond / static_cast<double>(period)));
          // Looked into alone, the drive writes --overlays of its frames too.
          TrialResult nav_run =
              run_world(s, drive, nav_frames, period, a.only_trial ? a.overlays : 0, prefix,
                        RunReport::kTrajectory, nullptr);
          results.back().navigation = std::move(nav_run.navigation);
          results.back().navigation.segmentation = nav_run.segmentation;
          results.back().collisions += nav_run.collisions;
          results.back().events.insert(results.back().events.end(), nav_run.events.begin(),
                                       nav_run.events.end());
          results.back().digest += nav_run.digest;
          results.back().images.insert(results.back().images.end(), nav_run.images.begin(),
                                       nav_run.images.end());
        } else {
          results.back().scenarios.emplace_back("no reachable goal");  // not driven
        }
      }
      if (!a.quiet) {
        std::fprintf(stderr, "%sgroundeye sim: trial %u/%u%s", s.tty ? "\r" : "", k + 1, a.trials,
                     s.tty ? (k + 1 == a.trials ? "\n" : "   ") : "\n");
      }
    }
  } else {
    sim::World w;
    try {
      w = a.world.empty() ? sim::default_world(s.base) : sim::load_world_file(a.world, s.base);
    } catch (const sim::WorldError& e) {
      throw ConfigError(e.what());  // a bad input file: exit code 2, like a bad robot file
    }
    if (a.seed) w.seed = *a.seed;
    world_name = w.name;
    if (!a.quiet) {
      std::fprintf(stderr, "groundeye sim: %s\n",
                   w.goal               ? kGoalNote
                   : w.joystick.empty() ? kScriptedPathNote
                                        : kJoystickNote);
    }
    seed = w.seed;
    const std::uint64_t frames =
        a.frames > 0 ? a.frames
                     : static_cast<std::uint64_t>(std::ceil(w.duration_s * core::kNanosPerSecond /
                                                            static_cast<double>(period)));
    results.push_back(
        run_world(s, w, frames, period, a.overlays, "overlay_", RunReport::kFull, w.name.c_str()));
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string metrics = (fs::path(a.out) / "metrics.json").string();
  // Lin et al. Table I on this robot: distance by projection and ray tracing (issue 5).
  std::string distance;
  if (!a.no_distance && s.pipeline->has_grid()) {
    if (!a.quiet) std::fprintf(stderr, "groundeye sim: distance trials (a box 1.6 to 6 m ahead)\n");
    const DistanceReport dr = run_distance_trials(s.config, seed);
    distance = distance_json(dr);
    if (!a.quiet) {
      std::fprintf(stderr,
                   "groundeye sim: distance: median relative error %.2f%% within %.0f m (%zu "
                   "boxes)\n",
                   dr.median_relative_error_within * 100.0, dr.within_mm / 1000.0,
                   dr.trials_within);
    }
  }
  write_metrics(s, world_name, seed, results, a.trials > 0, wall_s, distance, metrics);

  std::uint64_t frames = 0, collisions = 0, nav_runs = 0, nav_reached = 0;
  SegmentationScore seg;
  for (const TrialResult& r : results) {
    frames += r.frames;
    collisions += r.collisions;
    seg.add(r.segmentation);
    if (r.navigation.enabled && !r.navigation.joystick) {
      ++nav_runs;
      if (r.navigation.reached) ++nav_reached;
    }
  }
  char seg_text[96] = "segmentation: no floor model";
  if (seg.frames > 0) {
    std::snprintf(seg_text, sizeof seg_text, "pixel accuracy %.3f, mean Tanimoto %.3f",
                  static_cast<double>(seg.correct) / static_cast<double>(seg.pixels),
                  seg.tanimoto_sum / static_cast<double>(seg.frames));
  }
  char nav_text[64] = "";
  if (nav_runs > 0) {
    std::snprintf(nav_text, sizeof nav_text, ", goals reached %llu/%llu",
                  static_cast<unsigned long long>(nav_reached),
                  static_cast<unsigned long long>(nav_runs));
  }
  std::printf(
      "groundeye sim: %s%s, seed %llu: %llu frames in %.1f s (%.0f frames/s), %llu collisions%s, "
      "%s -> %s\n",
      world_name.c_str(), a.trials > 0 ? (" x" + std::to_string(a.trials) + " trials").c_str() : "",
      static_cast<unsigned long long>(seed), static_cast<unsigned long long>(frames), wall_s,
      wall_s > 0 ? static_cast<double>(frames) / wall_s : 0.0,
      static_cast<unsigned long long>(collisions), nav_text, seg_text, a.out.c_str());
  if (frames == 0) {
    std::fprintf(stderr, "groundeye sim: no frame reached the end of the pipeline\n");
    return 4;
  }
  return 0;
}

}  // namespace

Command add_sim_command(CLI::App& app) {
  auto args = std::make_shared<SimArgs>();
  CLI::App* cmd = app.add_subcommand(
      "sim",
      "Run the perception pipeline in the simulated world (hal/sim), in lockstep: reproducible\n"
      "to the byte from the seed. Writes to --out: overlay PNGs (camera frame, true floor\n"
      "outline, predicted floor when the segmentation has a model), trajectory.png, the\n"
      "occupancy grid (map.png, map.pgm + map.yaml for ROS map_server, map_occupancy.int8)\n"
      "and metrics.json. A world with a goal is driven there by the planner; one with a\n"
      "joystick script semi-autonomously (drive.csv: the planner's pose, command and stop\n"
      "reason each cycle); others follow their scripted path. --trials runs\n"
      "random rooms: 10 views for the segmentation figures (trialNNN_view0009.png), then a\n"
      "drive to a goal 3-5 m ahead for the navigation figures (trialNNN_trajectory.png,\n"
      "trialNNN_map.png: the local grid at the end).\n"
      "Scenario worlds are in hal/sim/worlds/.");
  cmd->add_option(
         "-c,--config", args->config,
         "Robot file (YAML): geometry, camera and sensors; its drivers are replaced by the "
         "simulated ones. Default: the built-in demo robot.")
      ->check(CLI::ExistingFile);
  CLI::Option* world = cmd->add_option("-w,--world", args->world,
                                       "World file (YAML). Default: the built-in default world.");
  world->check(CLI::ExistingFile);
  CLI::Option* trials = cmd->add_option(
      "--trials", args->trials,
      "Run N random worlds (rooms, textures, obstacles, paths; 10 views each, as Lin et al. "
      "V.B) instead of one world.");
  trials->excludes(world);
  cmd->add_option("--seed", args->seed,
                  "Seed: of the random trials (default 1), or replaces the world file's seed.");
  cmd->add_option("-n,--frames", args->frames,
                  "Frames to run (default: the world's duration_s at camera.fps).");
  cmd->add_option("--overlays", args->overlays, "Overlay PNGs to write, spread over the run.")
      ->capture_default_str();
  cmd->add_option("-o,--out", args->out, "Report folder.")->capture_default_str();
  cmd->add_option("--ground-points", args->ground_points,
                  "Ground feature points per frame handed to the segmentation, standing in for\n"
                  "the motion lane: features of the previous frame that pass its ground test\n"
                  "(see --ground-features and --ground-test-baseline-mm), tracked to where the\n"
                  "camera sees them now. Each anchors the floor and fills the odd patch under it\n"
                  "(tape, paper); a colour 3 of them agree on is floor (a rug); 0: none.")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  cmd->add_option("--obstacle-points", args->obstacle_points,
                  "Obstacle feature points per frame, standing in for the motion lane: features\n"
                  "below the horizon that fail its ground test (Gittoes & Green III.A's obstacle\n"
                  "features), tracked like the ground points and triangulated from the robot's\n"
                  "motion (depth error 0.5 px over the test's baseline). Each clears its image\n"
                  "columns above the floor under it in the segmentation (with a neighbour whose\n"
                  "foot is within 200 mm, the columns between them too), adds its colour to what\n"
                  "the segmentation knows is not floor, and marks its grid cell as an echo does;\n"
                  "0: none.")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  cmd->add_option("--ground-features", args->ground_features,
                  "Which floor pixels the motion-lane stand-in takes as features: uniform\n"
                  "(random ones) or corners (the strongest, as Gittoes & Green III.A select\n"
                  "them; they gather on tape and seams, and next to obstacles' bases).")
      ->check(CLI::IsMember({"uniform", "corners"}))
      ->capture_default_str();
  cmd->add_option("--ground-test-baseline-mm", args->ground_test_baseline_mm,
                  "The motion lane's ground test (Gittoes & Green III.A: a feature's motion\n"
                  "over this much camera travel matches the floor's within 40 mm) also passes\n"
                  "features low on obstacles, under 40 H / (B + 40) mm for a camera H mm up:\n"
                  "the stand-in hands those to the segmentation too, as wrong ground points.\n"
                  "0: a perfect test, true floor points only.")
      ->check(CLI::Range(0.0, 10000.0))
      ->capture_default_str();
  cmd->add_flag("--no-navigation", args->no_navigation,
                "Trials: score the segmentation views only, without the drive to a goal.");
  cmd->add_flag("--no-distance", args->no_distance,
                "Skip the distance trials (a box 1.6 to 6 m ahead, Lin et al. Table I) that\n"
                "fill metrics.json's \"distance\".");
  cmd->add_option("--trial-seconds", args->trial_seconds,
                  "Trials: simulated time the planner gets to reach each goal.")
      ->check(CLI::Range(1.0, 3600.0))
      ->capture_default_str();
  cmd->add_option("--trial", args->only_trial,
                  "With --trials N: run only room K (0-based) of those N, the same room as in the\n"
                  "full run (to look into one trial's outcome); writes --overlays of its 10\n"
                  "views (trialNNN_viewFFFF.png) instead of the last one alone and --overlays of\n"
                  "its drive (trialNNN_driveFFFF.png), the drive's planner cycles as\n"
                  "trialNNN_drive.csv, and the room as trialNNN_world.yaml (with its goal) to\n"
                  "edit or rerun with -w.")
      ->needs(trials);
  cmd->add_flag("-q,--quiet", args->quiet, "Print only the summary line.");
  return {cmd, [args] { return run_sim(*args); }};
}

}  // namespace ge::app
