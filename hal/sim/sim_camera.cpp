#include "hal/sim/sim_camera.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace ge::hal::sim {

using core::ErrorCode;
using core::make_error;

SimCamera::SimCamera(SimWorld& world, const CameraModel& model, core::Nanos frame_period_ns,
                     std::size_t truth_slots)
    : world_(world),
      renderer_(model, world.scene(), world.world().seed, world.world().camera),
      frame_period_ns_(frame_period_ns),
      truth_(std::max<std::size_t>(truth_slots, 1)),
      last_delivered_(static_cast<std::size_t>(model.width) * model.height * 2) {
  const std::size_t n = static_cast<std::size_t>(model.width) * model.height;
  for (GroundTruth& t : truth_) {
    t.labels.resize(n);
    t.depth_mm.resize(n);
  }
}

CameraFormat SimCamera::format() const noexcept {
  const CameraModel& m = renderer_.model();
  const std::uint32_t fps =
      frame_period_ns_ > 0 ? static_cast<std::uint32_t>(core::kNanosPerSecond / frame_period_ns_)
                           : 0;
  return CameraFormat{m.width, m.height, PixelFormat::kYuyv, fps};
}

core::Status SimCamera::start() {
  const CameraModel& m = renderer_.model();
  if (m.width == 0 || m.height == 0 || m.width % 2 != 0) {
    return make_error(ErrorCode::kInvalidArgument,
                      "SimCamera::start: width and height must be > 0 and width even (YUYV)");
  }
  if (faults_.disconnected()) return mock::injected_disconnect();
  if (streaming_) return core::Status::ok_status();
  streaming_ = true;
  sequence_ = 0;
  last_frame_ns_.reset();
  return core::Status::ok_status();
}

void SimCamera::stop() noexcept {
  streaming_ = false;
}

core::Status SimCamera::set_controls(const ExposureControls& controls) {
  controls_ = controls;
  return core::Status::ok_status();
}

const GroundTruth* SimCamera::truth(std::uint32_t sequence) const noexcept {
  const GroundTruth& t = truth_[sequence % truth_.size()];
  return t.valid && t.sequence == sequence ? &t : nullptr;
}

core::Result<FrameInfo> SimCamera::capture(std::span<std::uint8_t> dst,
                                           core::Nanos /*timeout_ns: never waits*/) noexcept {
  const mock::FaultAction fault = faults_.on_call();
  if (fault.disconnected) return mock::injected_disconnect();
  const CameraFormat fmt = format();
  if (dst.size() < fmt.frame_bytes()) {
    return make_error(ErrorCode::kInvalidArgument,
                      "SimCamera::capture: dst is smaller than format().frame_bytes()");
  }
  if (!streaming_) {
    return make_error(ErrorCode::kStopped, "SimCamera::capture: not streaming; call start()");
  }
  const core::Nanos now_ns = world_.now_ns();
  if (frame_period_ns_ > 0 && last_frame_ns_ && now_ns - *last_frame_ns_ < frame_period_ns_) {
    return make_error(ErrorCode::kWouldBlock,
                      "SimCamera::capture: next frame not due yet; step the world");
  }
  if (fault.error != ErrorCode::kOk) return mock::injected_error(fault.error);
  last_frame_ns_ = now_ns;
  const std::uint32_t sequence = sequence_++;
  const std::uint64_t index = frames_produced_++;
  if (fault.drop) {
    return make_error(ErrorCode::kWouldBlock, "SimCamera::capture: frame dropped (injected)");
  }

  FrameInfo info;
  info.stamp_ns = now_ns - fault.lag_ns;
  info.sequence = sequence;
  info.width = fmt.width;
  info.height = fmt.height;
  info.format = PixelFormat::kYuyv;
  info.bytes_used = fmt.frame_bytes();
  if (fault.stuck && has_delivered_) {
    std::memcpy(dst.data(), last_delivered_.data(), fmt.frame_bytes());
    return info;
  }

  const World& w = world_.world();
  const double t_s = world_.time_s();
  const BaseState& base = world_.base();
  LightState light;
  light.brightness = static_cast<float>(world_.brightness_at(t_s));
  light.gradient_x_per_mm = static_cast<float>(w.lighting.gradient_x_per_m / 1000.0);
  light.gradient_y_per_mm = static_cast<float>(w.lighting.gradient_y_per_m / 1000.0);
  double wb_r = 1.0, wb_b = 1.0;
  if (w.lighting.white_balance_drift > 0.0 || controls_.auto_white_balance) {
    // A slowly wandering white balance: red and blue gains in opposition.
    const double a =
        std::max(w.lighting.white_balance_drift, controls_.auto_white_balance ? 0.03 : 0.0);
    const double s = a * std::sin(2 * 3.14159265358979 * t_s / w.lighting.white_balance_period_s);
    wb_r = 1.0 + s;
    wb_b = 1.0 - s;
  }
  const auto g = static_cast<float>(exposure_gain_);
  light.gain_r = g * static_cast<float>(wb_r);
  light.gain_g = g;
  light.gain_b = g * static_cast<float>(wb_b);
  // Rotation moves the image by fx * yaw rate * exposure pixels during the exposure.
  const float blur_px = w.camera.motion_blur ? static_cast<float>(std::fabs(base.yaw_rate_rad_s) *
                                                                  w.camera.exposure_ms / 1000.0 *
                                                                  renderer_.model().fx)
                                             : 0.0f;

  GroundTruth& truth = truth_[sequence % truth_.size()];
  const CameraPose pose = camera_pose(renderer_.model(), base.x_mm, base.y_mm, base.yaw_rad);
  truth.stats =
      renderer_.render(world_.scene(), pose, light, blur_px, index,
                       RenderTargets{dst.first(fmt.frame_bytes()), truth.labels, truth.depth_mm});
  truth.valid = true;
  truth.sequence = sequence;
  truth.stamp_ns = info.stamp_ns;
  truth.x_mm = base.x_mm;
  truth.y_mm = base.y_mm;
  truth.yaw_rad = base.yaw_rad;
  std::memcpy(last_delivered_.data(), dst.data(), fmt.frame_bytes());
  has_delivered_ = true;

  if (w.lighting.auto_exposure || controls_.auto_exposure) {
    // Auto exposure: the gain moves toward the one that would give the target mean luma,
    // with a first-order lag (slow, as webcams adapt over seconds).
    const double dt = last_exposure_s_ ? t_s - *last_exposure_s_ : 0.0;
    const double want =
        exposure_gain_ * w.lighting.target_luma / std::max(truth.stats.mean_luma, 1.0);
    const double k = std::min(1.0, dt / std::max(w.lighting.exposure_time_constant_s, 1e-3));
    exposure_gain_ = std::clamp(exposure_gain_ + (want - exposure_gain_) * k, 0.25, 4.0);
  }
  last_exposure_s_ = t_s;
  return info;
}

}  // namespace ge::hal::sim
