#include "host/nav/track_kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace ge::nav {

TrackSpeeds body_to_tracks(const BodyVelocity& body, const TrackParams& p) noexcept {
  const double b = p.track_width_mm / 2;
  const double ground_l = body.v_mm_s - body.omega_rad_s * b;
  const double ground_r = body.v_mm_s + body.omega_rad_s * b;
  TrackSpeeds t{ground_l / (1.0 - p.slip_left), ground_r / (1.0 - p.slip_right)};
  const double peak = std::max(std::fabs(t.left_mm_s), std::fabs(t.right_mm_s));
  if (peak > p.max_track_mm_s && peak > 0) {
    const double k = p.max_track_mm_s / peak;
    t.left_mm_s *= k;
    t.right_mm_s *= k;
  }
  return t;
}

BodyVelocity tracks_to_body(const TrackSpeeds& t, const TrackParams& p) noexcept {
  const double gl = t.left_mm_s * (1.0 - p.slip_left);
  const double gr = t.right_mm_s * (1.0 - p.slip_right);
  return {(gr + gl) / 2.0, (gr - gl) / p.track_width_mm};
}

Pose integrate(const Pose& pose, const BodyVelocity& body, double dt_s) noexcept {
  const double dpsi = body.omega_rad_s * dt_s;
  Pose out = pose;
  if (std::fabs(dpsi) < 1e-9) {
    out.x_mm += body.v_mm_s * dt_s * std::cos(pose.yaw_rad);
    out.y_mm += body.v_mm_s * dt_s * std::sin(pose.yaw_rad);
  } else {
    const double r = body.v_mm_s / body.omega_rad_s;
    out.x_mm += r * (std::sin(pose.yaw_rad + dpsi) - std::sin(pose.yaw_rad));
    out.y_mm -= r * (std::cos(pose.yaw_rad + dpsi) - std::cos(pose.yaw_rad));
  }
  out.yaw_rad = wrap_angle(pose.yaw_rad + dpsi);
  return out;
}

SlipEstimator::SlipEstimator(const SlipEstimatorConfig& config) noexcept : config_(config) {
  theta_ = {config.slip_left, config.slip_right, 0.0};
  // theta in [slip, slip, rad/s]; the prior's covariance relative to the measurement
  // noise (RLS with P = covariance / noise^2, so K = P phi / (1 + phi' P phi)).
  const double r = config.noise_mm_s * config.noise_mm_s;
  p_ = {};
  p_[0][0] = p_[1][1] = config.slip_sigma * config.slip_sigma / r;
  p_[2][2] = config.bias_sigma_rad_s * config.bias_sigma_rad_s / r;
  max_trace_ = p_[0][0] + p_[1][1] + p_[2][2];
}

void SlipEstimator::update(const TrackSpeeds& t, double imu_yaw_rate_rad_s) noexcept {
  if (!std::isfinite(t.left_mm_s) || !std::isfinite(t.right_mm_s) ||
      !std::isfinite(imu_yaw_rate_rad_s)) {
    return;
  }
  if (std::max(std::fabs(t.left_mm_s), std::fabs(t.right_mm_s)) < config_.min_speed_mm_s) return;
  const double tw = config_.track_width_mm;
  const std::array<double, 3> phi{-t.left_mm_s, t.right_mm_s, -tw};
  const double y = t.right_mm_s - t.left_mm_s - tw * imu_yaw_rate_rad_s;
  std::array<double, 3> pphi{};
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) pphi[i] += p_[i][j] * phi[j];
  }
  double denom = 1.0;
  for (std::size_t i = 0; i < 3; ++i) denom += phi[i] * pphi[i];
  double pred = 0;
  for (std::size_t i = 0; i < 3; ++i) pred += phi[i] * theta_[i];
  const double err = y - pred;
  for (std::size_t i = 0; i < 3; ++i) theta_[i] += pphi[i] / denom * err;
  double trace = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) p_[i][j] -= pphi[i] * pphi[j] / denom;
    trace += p_[i][i];
  }
  // Forget old samples, but never beyond the prior's trace (no wind-up while unexcited).
  if (trace / config_.forgetting < max_trace_) {
    for (auto& row : p_) {
      for (double& v : row) v /= config_.forgetting;
    }
  }
  ++updates_;
}

double SlipEstimator::slip_left() const noexcept {
  return std::clamp(theta_[0], 0.0, 0.9);
}
double SlipEstimator::slip_right() const noexcept {
  return std::clamp(theta_[1], 0.0, 0.9);
}

}  // namespace ge::nav
