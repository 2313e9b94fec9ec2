#include "hal/sim/sim_range_sensor_array.hpp"

#include <cmath>

namespace ge::hal::sim {

SimRangeSensorArray::SimRangeSensorArray(const SimWorld& world, std::vector<RangerModel> sensors)
    : world_(world),
      sensors_(std::move(sensors)),
      current_(sensors_.size()),
      delivered_(sensors_.size()),
      next_due_ns_(sensors_.size(), world.now_ns()),
      rng_(make_rng(world.world().seed, Stream::kSonar)) {}

double SimRangeSensorArray::true_range_mm(std::size_t i) const noexcept {
  const RangerModel& s = sensors_[i];
  const BaseState& b = world_.base();
  const double c = std::cos(b.yaw_rad), sn = std::sin(b.yaw_rad);
  const Vec3 origin{static_cast<float>(b.x_mm + c * s.x_mm - sn * s.y_mm),
                    static_cast<float>(b.y_mm + sn * s.x_mm + c * s.y_mm),
                    static_cast<float>(s.z_mm)};
  const double axis = b.yaw_rad + s.yaw_deg * kDeg;
  const double half = s.beam_width_deg * kDeg / 2;
  const float max_t = static_cast<float>(2.0 * s.max_mm);
  double best = -1.0;
  // 25 rays: the axis, and rings of 8 and 16 at half and full cone half-angle.
  constexpr int kRings[3] = {1, 8, 16};
  for (int ring = 0; ring < 3; ++ring) {
    const double off = half * ring / 2.0;
    for (int k = 0; k < kRings[ring]; ++k) {
      const double phi = 2 * 3.14159265358979 * k / kRings[ring];
      const double az = axis + off * std::cos(phi), el = off * std::sin(phi);
      const Vec3 dir{static_cast<float>(std::cos(el) * std::cos(az)),
                     static_cast<float>(std::cos(el) * std::sin(az)),
                     static_cast<float>(std::sin(el))};
      Hit hit;
      if (world_.scene().cast_obstacles(origin, dir, max_t, hit) && (best < 0 || hit.t < best)) {
        best = hit.t;
      }
    }
  }
  return best;
}

core::Status SimRangeSensorArray::read(std::span<RangeReading> out) noexcept {
  const mock::FaultAction fault = faults_.on_call();
  if (fault.disconnected) return mock::injected_disconnect();
  if (out.size() < sensors_.size()) {
    return core::make_error(core::ErrorCode::kInvalidArgument,
                            "SimRangeSensorArray::read: out is smaller than count()");
  }
  const core::Nanos now = world_.now_ns();
  const SonarModel& model = world_.world().sonar;
  const auto period = static_cast<core::Nanos>(model.period_ms * core::kNanosPerMilli);
  for (std::size_t i = 0; i < sensors_.size(); ++i) {
    if (now < next_due_ns_[i]) continue;
    next_due_ns_[i] = now + period;
    const RangerModel& s = sensors_[i];
    RangeReading r;
    r.stamp_ns = now;
    const double truth = true_range_mm(i);
    const double noisy = truth + model.noise_mm * rng_.normal();
    const bool lost = rng_.chance(model.dropout);
    if (truth < 0 || lost || noisy > s.max_mm) {
      r.status = RangeStatus::kNoEcho;
    } else if (noisy < s.min_mm) {
      r.status = RangeStatus::kTooClose;
    } else {
      r.status = RangeStatus::kValid;
      r.range_mm = static_cast<std::uint32_t>(std::lround(noisy));
    }
    current_[i] = r;
  }
  if (fault.error != core::ErrorCode::kOk) return mock::injected_error(fault.error);
  if (fault.drop) {
    return core::make_error(core::ErrorCode::kWouldBlock,
                            "SimRangeSensorArray::read: readings dropped (injected)");
  }
  const std::vector<RangeReading>& src = fault.stuck && has_delivered_ ? delivered_ : current_;
  for (std::size_t i = 0; i < sensors_.size(); ++i) {
    out[i] = src[i];
    if (fault.stuck) out[i].stamp_ns = now;
    out[i].stamp_ns -= fault.lag_ns;
  }
  if (!(fault.stuck && has_delivered_)) {
    for (std::size_t i = 0; i < sensors_.size(); ++i) delivered_[i] = current_[i];
  }
  has_delivered_ = true;
  return core::Status::ok_status();
}

}  // namespace ge::hal::sim
