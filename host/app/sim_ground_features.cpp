#include "host/app/sim_ground_features.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace ge::app {

namespace sim = hal::sim;

SimGroundFeatures::SimGroundFeatures(const sim::CameraModel& model, int factor,
                                     std::uint32_t wanted, FeatureChoice choice, std::uint64_t seed)
    : model_(model),
      factor_(factor < 1 ? 1 : factor),
      wanted_(wanted),
      choice_(choice),
      rng_(seed),
      floor_(static_cast<int>(model.height), static_cast<int>(model.width), CV_8UC1),
      interior_(floor_.size(), CV_8UC1),
      mask_(static_cast<int>(model.height) / factor_, static_cast<int>(model.width) / factor_,
            CV_8UC1) {
  points_.reserve(wanted);
  corners_.reserve(wanted);
}

void SimGroundFeatures::select(const vision::ConstPlaneView& luma, const sim::GroundTruth& truth) {
  points_.clear();
  const int w = floor_.cols, h = floor_.rows;
  if (wanted_ == 0 || !truth.valid || truth.labels.size() != static_cast<std::size_t>(w) * h ||
      luma.width != mask_.cols || luma.height != mask_.rows) {
    return;
  }
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* l = truth.labels.data() + static_cast<std::size_t>(y) * w;
    std::uint8_t* f = floor_.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x)
      f[x] = l[x] == static_cast<std::uint8_t>(sim::Label::kFloor) ? 255 : 0;
  }
  // All floor within 4 capture pixels (the 9 x 9 neighbourhood), the border not floor.
  cv::erode(floor_, interior_, cv::getStructuringElement(cv::MORPH_RECT, {9, 9}), {-1, -1}, 1,
            cv::BORDER_CONSTANT, cv::Scalar(0));
  const int half = factor_ / 2;
  for (int y = 0; y < mask_.rows; ++y) {
    std::uint8_t* m = mask_.ptr<std::uint8_t>(y);
    const std::uint8_t* in = interior_.ptr<std::uint8_t>(y * factor_ + half);
    for (int x = 0; x < mask_.cols; ++x) m[x] = in[x * factor_ + half];
  }
  corners_.clear();
  if (choice_ == FeatureChoice::kCorners) {
    const cv::Mat image(luma.height, luma.width, CV_8UC1, const_cast<std::uint8_t*>(luma.data),
                        static_cast<std::size_t>(luma.stride));
    cv::goodFeaturesToTrack(image, corners_, static_cast<int>(wanted_), 0.01, 8.0, mask_, 3, false);
  } else {
    for (std::uint32_t attempt = 0; attempt < wanted_ * 8 && corners_.size() < wanted_; ++attempt) {
      rng_ = rng_ * 6364136223846793005ULL + 1442695040888963407ULL;  // PCG step
      const int x = static_cast<int>((rng_ >> 33) % static_cast<std::uint64_t>(mask_.cols));
      const int y = static_cast<int>((rng_ >> 17) % static_cast<std::uint64_t>(mask_.rows));
      if (mask_.at<std::uint8_t>(y, x) != 0)
        corners_.emplace_back(static_cast<float>(x), static_cast<float>(y));
    }
  }
  const sim::CameraPose pose = sim::camera_pose(model_, truth.x_mm, truth.y_mm, truth.yaw_rad);
  for (const cv::Point2f& c : corners_) {
    // The capture pixel at the working pixel's centre, its ray, the floor plane z = 0.
    const int u = static_cast<int>(std::lround(c.x)) * factor_ + half;
    const int v = static_cast<int>(std::lround(c.y)) * factor_ + half;
    double xn = 0, yn = 0;
    sim::undistort(model_, (u - model_.cx) / model_.fx, (v - model_.cy) / model_.fy, xn, yn);
    const sim::Vec3 dir =
        pose.forward + static_cast<float>(xn) * pose.right + static_cast<float>(yn) * pose.down;
    if (dir.z >= -1e-6f) continue;  // at or above the horizon: no floor point
    const float t = -pose.origin.z / dir.z;
    const sim::Vec3 p = pose.origin + t * dir;
    points_.push_back({p.x, p.y, 0.0f});
  }
}

void SimGroundFeatures::track(const sim::Scene& scene, double x_mm, double y_mm, double yaw_rad,
                              std::vector<vision::ImagePoint>& out) const {
  out.clear();
  const sim::CameraPose pose = sim::camera_pose(model_, x_mm, y_mm, yaw_rad);
  const double w = model_.width, h = model_.height;
  for (const sim::Vec3& p : points_) {
    double u = 0, v = 0;
    if (!sim::project(model_, pose, p, u, v)) continue;
    if (!(u >= 0 && v >= 0 && u < w && v < h)) continue;
    // Hidden when an obstacle lies between the camera and the point (t in (0, 1) along the
    // segment from the camera to it).
    sim::Hit hit;
    if (scene.cast_obstacles(pose.origin, p - pose.origin, 0.999f, hit)) continue;
    out.push_back({static_cast<std::int32_t>(u) / factor_, static_cast<std::int32_t>(v) / factor_});
  }
}

}  // namespace ge::app
