#pragma once
// Tracked or differential base, HMMR eq. 11:
//   d/dt [x y psi]^T = R_z(psi) 1/(2b) [b V_r (1 - i_r) + b V_l (1 - i_l), 0,
//                                       V_r (1 - i_r) - V_l (1 - i_l)]^T
// with V the theoretical (track surface) speed of a side, i its slip coefficient and 2b the
// track width. The inverse gives the track speeds for a body velocity: the ground speed a
// side must make good, divided by (1 - i). A differential base is the case i = 0.
//
// SlipEstimator (HMMR: "updated by comparing motor driver commands and IMU data in
// real-time"): eq. 11's yaw row rearranged is linear in the slips and the gyro's bias beta,
//   y = V_r - V_l - 2b * omega_imu = i_r V_r - i_l V_l - 2b beta,
// so recursive least squares over theta = [i_l, i_r, beta] with phi = [-V_l, V_r, -2b]
// estimates them from track speeds (encoders, or steady commands) and the IMU yaw rate.
// Straight driving only observes i_r - i_l, turning on the spot only i_r + i_l; a mix of
// both identifies each. The covariance is not inflated by forgetting in directions the
// motion does not excite (capped at its initial trace), so estimates hold still there.

#include <array>

#include "host/nav/nav_types.hpp"

namespace ge::nav {

struct BodyVelocity {
  double v_mm_s = 0;       // forward
  double omega_rad_s = 0;  // yaw rate, CCW
};

struct TrackSpeeds {
  double left_mm_s = 0, right_mm_s = 0;  // track surface speeds
};

struct TrackParams {
  double track_width_mm = 300;  // 2b
  double slip_left = 0, slip_right = 0;
  double max_track_mm_s = 500;
};

// Inverse of eq. 11: the track speeds that make (v, omega) good on the ground. When a side
// would exceed max_track_mm_s both are scaled down together (the curvature is kept).
[[nodiscard]] TrackSpeeds body_to_tracks(const BodyVelocity& body, const TrackParams& p) noexcept;

// Eq. 11 forward: the body velocity the track speeds give.
[[nodiscard]] BodyVelocity tracks_to_body(const TrackSpeeds& tracks, const TrackParams& p) noexcept;

// Integrates eq. 11 for dt_s with the body velocity held (exact arc).
[[nodiscard]] Pose integrate(const Pose& pose, const BodyVelocity& body, double dt_s) noexcept;

struct SlipEstimatorConfig {
  double track_width_mm = 300;
  double slip_left = 0, slip_right = 0;  // initial values (robot file)
  double slip_sigma = 0.1;               // prior standard deviation of a slip
  double bias_sigma_rad_s = 0.02;        // prior standard deviation of the gyro bias
  double noise_mm_s = 5;                 // standard deviation of y (encoders + gyro)
  double forgetting = 0.999;             // per update
  double min_speed_mm_s = 40;            // no update while both tracks are slower
};

class SlipEstimator {
 public:
  explicit SlipEstimator(const SlipEstimatorConfig& config) noexcept;
  // One sample: track speeds over the interval and the IMU's yaw rate over the same one.
  void update(const TrackSpeeds& tracks, double imu_yaw_rate_rad_s) noexcept;
  // Slips clamped to [0, 0.9] (eq. 11's inverse divides by 1 - i).
  [[nodiscard]] double slip_left() const noexcept;
  [[nodiscard]] double slip_right() const noexcept;
  [[nodiscard]] double gyro_bias_rad_s() const noexcept { return theta_[2]; }
  [[nodiscard]] std::size_t updates() const noexcept { return updates_; }

 private:
  SlipEstimatorConfig config_;
  std::array<double, 3> theta_{};
  std::array<std::array<double, 3>, 3> p_{};
  double max_trace_ = 0;
  std::size_t updates_ = 0;
};

}  // namespace ge::nav
