#include "hal/sim/sim_world.hpp"

#include <algorithm>
#include <cmath>

#include "hal/sim/rng.hpp"

namespace ge::hal::sim {

SimWorld::SimWorld(const World& world, const BaseModel& base, core::ManualClock& clock)
    : scene_(world), model_(base), clock_(clock), t0_ns_(clock.now_ns()) {
  base_.x_mm = world.start.x_mm;
  base_.y_mm = world.start.y_mm;
  base_.yaw_rad = world.start.yaw_deg * 3.14159265358979 / 180.0;
  odometry_ = {base_.x_mm, base_.y_mm, base_.yaw_rad};
  Rng rng = make_rng(world.seed, Stream::kEncoders);
  for (double& s : encoder_scale_) s = 1.0 + world.base.encoder_noise * rng.normal();
  events_.reserve(kMaxCollisionEvents);
}

double SimWorld::time_s() const noexcept {
  return static_cast<double>(sim_ns_) / core::kNanosPerSecond;
}

void SimWorld::command_tracks(double left_mm_s, double right_mm_s) noexcept {
  const double v = model_.max_speed_mm_s;
  base_.target_mm_s = {std::clamp(left_mm_s, -v, v), std::clamp(right_mm_s, -v, v)};
}

double SimWorld::brightness_at(double t_s) const noexcept {
  double b = world().lighting.brightness;
  for (const LightChange& c : world().lighting.changes) {
    if (t_s >= c.at_s) b = c.brightness;
  }
  return b;
}

bool SimWorld::collides(double x_mm, double y_mm, double yaw_rad, std::uint16_t* obstacle,
                        double margin_mm) const noexcept {
  const FloorRect robot = make_rect(x_mm, y_mm, yaw_rad, model_.length_mm + 2 * margin_mm,
                                    model_.width_mm + 2 * margin_mm);
  for (const Footprint& f : scene_.footprints()) {
    if (f.z0 >= model_.height_mm) continue;
    if (overlaps(robot, f)) {
      if (obstacle != nullptr) *obstacle = f.obstacle;
      return true;
    }
  }
  return false;
}

void SimWorld::substep(double dt) noexcept {
  const BaseSim& sim = world().base;
  const double old_forward = base_.forward_mm_s;
  for (std::size_t s = 0; s < 2; ++s) {
    const double v = base_.track_mm_s[s], target = base_.target_mm_s[s];
    // Speeding up is limited by max_accel, slowing down (or reversing) by max_decel.
    const bool speeding_up = target * v >= 0.0 && std::fabs(target) > std::fabs(v);
    const double limit = (speeding_up ? model_.max_accel_mm_s2 : model_.max_decel_mm_s2) * dt;
    base_.track_mm_s[s] = v + std::clamp(target - v, -limit, limit);
  }
  // HMMR eq. 11.
  const double vl = base_.track_mm_s[0] * (1.0 - sim.slip_left);
  const double vr = base_.track_mm_s[1] * (1.0 - sim.slip_right);
  const double forward = (vr + vl) / 2.0;
  const double yaw_rate = (vr - vl) / model_.track_width_mm;
  // Exact integration along the arc for speeds held over the substep.
  const double dyaw = yaw_rate * dt;
  double dx = 0.0, dy = 0.0;
  if (std::fabs(dyaw) < 1e-9) {
    dx = forward * dt * std::cos(base_.yaw_rad);
    dy = forward * dt * std::sin(base_.yaw_rad);
  } else {
    const double r = forward / yaw_rate;
    dx = r * (std::sin(base_.yaw_rad + dyaw) - std::sin(base_.yaw_rad));
    dy = -r * (std::cos(base_.yaw_rad + dyaw) - std::cos(base_.yaw_rad));
  }
  std::uint16_t hit = 0;
  if (collides(base_.x_mm + dx, base_.y_mm + dy, base_.yaw_rad + dyaw, &hit)) {
    // The robot pushes against the obstacle: it does not move and its tracks stall.
    if (!base_.in_contact) {
      ++collisions_;
      if (events_.size() < kMaxCollisionEvents) {
        events_.push_back({t0_ns_ + sim_ns_, hit, base_.x_mm, base_.y_mm});
      }
    }
    base_.in_contact = true;
    base_.track_mm_s = {0.0, 0.0};
    base_.forward_mm_s = 0.0;
    base_.yaw_rate_rad_s = 0.0;
    base_.forward_accel_mm_s2 = -old_forward / dt;
    return;
  }
  base_.x_mm += dx;
  base_.y_mm += dy;
  base_.yaw_rad = std::remainder(base_.yaw_rad + dyaw, 2 * 3.14159265358979);
  if (base_.in_contact) {
    base_.in_contact = collides(base_.x_mm, base_.y_mm, base_.yaw_rad, nullptr, kContactReleaseMm);
  }
  base_.forward_mm_s = forward;
  base_.yaw_rate_rad_s = yaw_rate;
  base_.forward_accel_mm_s2 = (forward - old_forward) / dt;
  // Encoders see track travel, not ground travel.
  double travel[2];
  for (std::size_t s = 0; s < 2; ++s) {
    travel[s] = base_.track_mm_s[s] * dt * encoder_scale_[s];
    base_.measured_travel_mm[s] += travel[s];
    base_.encoder_counts[s] = static_cast<std::int64_t>(
        std::floor(base_.measured_travel_mm[s] * sim.counts_per_m / 1000.0));
  }
  // Odometry: dead reckoning from the encoders with the nominal (slip-free) kinematics.
  const double ds = (travel[0] + travel[1]) / 2.0;
  const double dth = (travel[1] - travel[0]) / model_.track_width_mm;
  odometry_.x_mm += ds * std::cos(odometry_.yaw_rad + dth / 2);
  odometry_.y_mm += ds * std::sin(odometry_.yaw_rad + dth / 2);
  odometry_.yaw_rad = std::remainder(odometry_.yaw_rad + dth, 2 * 3.14159265358979);
}

void SimWorld::step(core::Nanos dt_ns) noexcept {
  core::Nanos left = dt_ns;
  while (left > 0) {
    const core::Nanos d = std::min(left, kPhysicsStepNs);
    sim_ns_ += d;
    scene_.set_time(time_s());
    substep(static_cast<double>(d) / core::kNanosPerSecond);
    clock_.advance(d);
    if (observer_ != nullptr) observer_->after_substep(*this);
    left -= d;
  }
}

void path_command(std::span<const PathSegment> path, double t_s, double& left_mm_s,
                  double& right_mm_s) noexcept {
  double start = 0.0;
  for (const PathSegment& s : path) {
    if (t_s < start + s.duration_s) {
      left_mm_s = s.left_mm_s;
      right_mm_s = s.right_mm_s;
      return;
    }
    start += s.duration_s;
  }
  left_mm_s = right_mm_s = 0.0;
}

double path_duration_s(std::span<const PathSegment> path) noexcept {
  double d = 0.0;
  for (const PathSegment& s : path) d += s.duration_s;
  return d;
}

}  // namespace ge::hal::sim
