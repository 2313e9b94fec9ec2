#include "host/app/sim_ground_features.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace ge::app {

namespace sim = hal::sim;

bool GroundTest::passes(double h_mm, double camera_z_mm) const noexcept {
  if (h_mm == 0.0) return true;
  if (baseline_mm <= 0.0 || h_mm >= camera_z_mm) return false;
  // b |h| / (H - h) < e, without the division.
  return baseline_mm * std::abs(h_mm) < threshold_mm * (camera_z_mm - h_mm);
}

SimGroundFeatures::SimGroundFeatures(const sim::CameraModel& model, int factor,
                                     std::uint32_t wanted, FeatureChoice choice, std::uint64_t seed,
                                     GroundTest test, std::uint32_t obstacle_wanted)
    : model_(model),
      factor_(factor < 1 ? 1 : factor),
      wanted_(wanted),
      choice_(choice),
      rng_(seed),
      obstacle_rng_(seed ^ 0x9E3779B97F4A7C15ULL),
      test_(test),
      obstacle_wanted_(obstacle_wanted),
      floor_(static_cast<int>(model.height), static_cast<int>(model.width), CV_8UC1),
      interior_(floor_.size(), CV_8UC1),
      mask_(static_cast<int>(model.height) / factor_, static_cast<int>(model.width) / factor_,
            CV_8UC1),
      obstacle_(floor_.size(), CV_8UC1),
      obstacle_interior_(floor_.size(), CV_8UC1),
      obstacle_mask_(mask_.size(), CV_8UC1) {
  points_.reserve(wanted);
  obstacle_points_.reserve(obstacle_wanted);
  corners_.reserve(std::max(wanted, obstacle_wanted));
  point_at_.resize(static_cast<std::size_t>(mask_.rows) * static_cast<std::size_t>(mask_.cols));
}

void SimGroundFeatures::select(const vision::ConstPlaneView& luma, const sim::GroundTruth& truth) {
  points_.clear();
  obstacle_points_.clear();
  const int w = floor_.cols, h = floor_.rows;
  if ((wanted_ == 0 && obstacle_wanted_ == 0) || !truth.valid ||
      truth.labels.size() != static_cast<std::size_t>(w) * h || luma.width != mask_.cols ||
      luma.height != mask_.rows) {
    return;
  }
  const auto kFloor = static_cast<std::uint8_t>(sim::Label::kFloor);
  const auto kObstacle = static_cast<std::uint8_t>(sim::Label::kObstacle);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* l = truth.labels.data() + static_cast<std::size_t>(y) * w;
    std::uint8_t* f = floor_.ptr<std::uint8_t>(y);
    std::uint8_t* o = obstacle_.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      f[x] = l[x] == kFloor ? 255 : 0;
      o[x] = l[x] == kObstacle ? 255 : 0;
    }
  }
  // All floor (obstacle) within 4 capture pixels (the 9 x 9 neighbourhood), the border not.
  const cv::Mat box9 = cv::getStructuringElement(cv::MORPH_RECT, {9, 9});
  cv::erode(floor_, interior_, box9, {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  if (obstacle_wanted_ > 0) {
    cv::erode(obstacle_, obstacle_interior_, box9, {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  const int half = factor_ / 2;
  const sim::CameraPose pose = sim::camera_pose(model_, truth.x_mm, truth.y_mm, truth.yaw_rad);
  // The ray of the capture pixel at working pixel (x, y)'s centre.
  auto ray = [&](int x, int y) {
    const int u = x * factor_ + half, v = y * factor_ + half;
    double xn = 0, yn = 0;
    sim::undistort(model_, (u - model_.cx) / model_.fx, (v - model_.cy) / model_.fy, xn, yn);
    return pose.forward + static_cast<float>(xn) * pose.right + static_cast<float>(yn) * pose.down;
  };
  // Candidates: the floor's interior (its point, the ray met with z = 0, is found for the
  // chosen pixels only), and obstacle pixels whose rendered point passes the ground test
  // (found here: the test needs it).
  // Obstacle features (obstacle_wanted_ > 0): obstacle interior pixels below the horizon
  // whose point fails the test, 255 in obstacle_mask_.
  const bool depth = truth.depth_mm.size() == truth.labels.size();
  const bool obstacles = depth && test_.baseline_mm > 0.0;
  const bool failing = depth && obstacle_wanted_ > 0;
  for (int y = 0; y < mask_.rows; ++y) {
    std::uint8_t* m = mask_.ptr<std::uint8_t>(y);
    std::uint8_t* om = obstacle_mask_.ptr<std::uint8_t>(y);
    const int v = y * factor_ + half;
    const std::uint8_t* in = interior_.ptr<std::uint8_t>(v);
    const std::uint8_t* oin = obstacle_interior_.ptr<std::uint8_t>(v);
    const std::uint8_t* label = truth.labels.data() + static_cast<std::size_t>(v) * w;
    for (int x = 0; x < mask_.cols; ++x) {
      const int u = x * factor_ + half;
      m[x] = in[u];
      om[x] = 0;
      if (m[x] != 0 || !(obstacles || failing) || label[u] != kObstacle) continue;
      const std::uint16_t d = truth.depth_mm[static_cast<std::size_t>(v) * w + u];
      if (d == 0 || d == 65535) continue;
      const sim::Vec3 p = pose.origin + static_cast<float>(d) * ray(x, y);
      const bool passes = test_.passes(p.z, pose.origin.z);
      if (passes && obstacles) {
        point_at_[static_cast<std::size_t>(y) * mask_.cols + x] = p;
        m[x] = 128;  // an obstacle's point that passes: a wrong ground point
      } else if (!passes && failing && oin[u] != 0 && p.z < pose.origin.z) {
        point_at_[static_cast<std::size_t>(y) * mask_.cols + x] = p;
        om[x] = 255;  // an obstacle feature below the horizon
      }
    }
  }
  choose(luma, mask_, wanted_, rng_);
  if (wanted_ > 0) {
    for (const cv::Point2f& c : corners_) {
      const int x = std::clamp(static_cast<int>(std::lround(c.x)), 0, mask_.cols - 1);
      const int y = std::clamp(static_cast<int>(std::lround(c.y)), 0, mask_.rows - 1);
      const std::uint8_t kind = mask_.at<std::uint8_t>(y, x);
      if (kind == 0) continue;
      if (kind == 128) {
        points_.push_back(point_at_[static_cast<std::size_t>(y) * mask_.cols + x]);
        continue;
      }
      const sim::Vec3 dir = ray(x, y);
      if (dir.z >= -1e-6f) continue;  // at or above the horizon: no floor point
      const sim::Vec3 p = pose.origin + (-pose.origin.z / dir.z) * dir;
      points_.push_back({p.x, p.y, 0.0f});
    }
  }
  if (obstacle_wanted_ > 0) {
    choose(luma, obstacle_mask_, obstacle_wanted_, obstacle_rng_);
    for (const cv::Point2f& c : corners_) {
      const int x = std::clamp(static_cast<int>(std::lround(c.x)), 0, mask_.cols - 1);
      const int y = std::clamp(static_cast<int>(std::lround(c.y)), 0, mask_.rows - 1);
      if (obstacle_mask_.at<std::uint8_t>(y, x) != 0)
        obstacle_points_.push_back(point_at_[static_cast<std::size_t>(y) * mask_.cols + x]);
    }
  }
}

void SimGroundFeatures::choose(const vision::ConstPlaneView& luma, const cv::Mat& mask,
                               std::uint32_t wanted, std::uint64_t& rng) {
  corners_.clear();
  if (wanted == 0) return;
  if (choice_ == FeatureChoice::kCorners) {
    const cv::Mat image(luma.height, luma.width, CV_8UC1, const_cast<std::uint8_t*>(luma.data),
                        static_cast<std::size_t>(luma.stride));
    cv::goodFeaturesToTrack(image, corners_, static_cast<int>(wanted), 0.01, 8.0, mask, 3, false);
  } else {
    for (std::uint32_t attempt = 0; attempt < wanted * 8 && corners_.size() < wanted; ++attempt) {
      rng = rng * 6364136223846793005ULL + 1442695040888963407ULL;  // PCG step
      const int x = static_cast<int>((rng >> 33) % static_cast<std::uint64_t>(mask.cols));
      const int y = static_cast<int>((rng >> 17) % static_cast<std::uint64_t>(mask.rows));
      if (mask.at<std::uint8_t>(y, x) != 0)
        corners_.emplace_back(static_cast<float>(x), static_cast<float>(y));
    }
  }
}

bool SimGroundFeatures::visible(const sim::Scene& scene, const sim::CameraPose& pose,
                                const sim::Vec3& p, vision::ImagePoint& at) const {
  double u = 0, v = 0;
  if (!sim::project(model_, pose, p, u, v)) return false;
  if (!(u >= 0 && v >= 0 && u < model_.width && v < model_.height)) return false;
  // Hidden when an obstacle lies between the camera and the point (t in (0, 1) along the
  // segment from the camera to it). A point on an obstacle lies on its surface: the cast
  // stops 10 mm short of it, or the surface itself would hide it.
  sim::Hit hit;
  const sim::Vec3 d = p - pose.origin;
  const float len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  const float max_t = p.z == 0.0f ? 0.999f : std::max(0.0f, 1.0f - 10.0f / std::max(len, 10.0f));
  if (scene.cast_obstacles(pose.origin, d, max_t, hit)) return false;
  at = {static_cast<std::int32_t>(u) / factor_, static_cast<std::int32_t>(v) / factor_};
  return true;
}

void SimGroundFeatures::track(const sim::Scene& scene, double x_mm, double y_mm, double yaw_rad,
                              std::vector<vision::ImagePoint>& out) const {
  out.clear();
  const sim::CameraPose pose = sim::camera_pose(model_, x_mm, y_mm, yaw_rad);
  vision::ImagePoint at;
  for (const sim::Vec3& p : points_)
    if (visible(scene, pose, p, at)) out.push_back(at);
}

void SimGroundFeatures::track_obstacles(const sim::Scene& scene, double x_mm, double y_mm,
                                        double yaw_rad, std::vector<mapping::FeaturePoint>& out) {
  out.clear();
  const sim::CameraPose pose = sim::camera_pose(model_, x_mm, y_mm, yaw_rad);
  // The triangulation's depth error per mm^2 of depth: s / (f b), s = 0.5 working pixels,
  // f the working focal length, b the test's baseline (none without one: a perfect test
  // stands for a perfect lane).
  const double f = model_.fx / factor_;
  const double per_mm2 = test_.baseline_mm > 0.0 ? 0.5 / (f * test_.baseline_mm) : 0.0;
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  vision::ImagePoint at;
  for (const sim::Vec3& p : obstacle_points_) {
    if (!visible(scene, pose, p, at)) continue;
    // Depth along the optical axis, off by a normal error (Box-Muller on two PCG draws).
    const sim::Vec3 d = p - pose.origin;
    const double z = d.x * pose.forward.x + d.y * pose.forward.y + d.z * pose.forward.z;
    auto uniform = [&] {
      obstacle_rng_ = obstacle_rng_ * 6364136223846793005ULL + 1442695040888963407ULL;
      return (static_cast<double>(obstacle_rng_ >> 11) + 0.5) / 9007199254740992.0;  // (0, 1)
    };
    const double g =
        std::sqrt(-2.0 * std::log(uniform())) * std::cos(6.283185307179586 * uniform());
    const double scale = z > 0.0 ? 1.0 + g * per_mm2 * z : 1.0;
    const double wx = pose.origin.x + scale * d.x, wy = pose.origin.y + scale * d.y,
                 wz = pose.origin.z + scale * d.z;
    const double dx = wx - x_mm, dy = wy - y_mm;
    out.push_back({static_cast<std::int32_t>(std::lround(c * dx + s * dy)),
                   static_cast<std::int32_t>(std::lround(-s * dx + c * dy)),
                   static_cast<std::int32_t>(std::lround(wz))});
  }
}

}  // namespace ge::app
