#include "hal/linux/hcsr04_array.hpp"

#include <algorithm>

#include "host/core/clock.hpp"

namespace ge::hal::linux_hal {

namespace {
using core::ErrorCode;
using core::make_error;
constexpr core::Nanos kTriggerPulseNs = 10 * core::kNanosPerMicro;

}  // namespace

Hcsr04Array::Hcsr04Array(std::span<const Hcsr04Sensor> sensors, const core::Clock& clock,
                         core::Nanos min_interval_ns)
    : sensors_(sensors.begin(), sensors.end()),
      readings_(sensors.size()),
      faults_(sensors.size()),
      no_echo_(sensors.size()),
      clock_(clock),
      min_interval_ns_(min_interval_ns) {}

core::Status Hcsr04Array::read(std::span<RangeReading> out) noexcept {
  if (out.size() < readings_.size()) {
    return make_error(ErrorCode::kInvalidArgument, "range reading span shorter than count()");
  }
  for (std::size_t i = 0; i < readings_.size(); ++i) out[i] = readings_[i];
  return {};
}

void Hcsr04Array::set_temperature_c(double celsius) noexcept {
  for (Hcsr04Sensor& s : sensors_) s.limits.temperature_c = celsius;
}

core::Status Hcsr04Array::measure_next() noexcept {
  if (sensors_.empty()) return make_error(ErrorCode::kInvalidArgument, "no HC-SR04 sensors");
  const core::Nanos now = clock_.now_ns();
  if (pinged_ && now - last_ping_ns_ < min_interval_ns_) {
    return make_error(ErrorCode::kWouldBlock, "HC-SR04: too soon after the previous ping");
  }
  const std::size_t i = next_;
  next_ = (next_ + 1) % sensors_.size();
  Hcsr04Sensor& s = sensors_[i];
  hcsr04::EchoTimer timer(s.limits);

  core::Result<bool> level = s.echo->get_value();
  if (!level.ok()) return level.error();
  if (const core::Status st = s.trigger->set_value(true); !st.ok()) return st;
  // The datasheet's 10 us pulse: a busy wait, far shorter than a scheduler tick.
  const core::Nanos pulse_end = core::monotonic_now_ns() + kTriggerPulseNs;
  while (core::monotonic_now_ns() < pulse_end) {
  }
  if (const core::Status st = s.trigger->set_value(false); !st.ok()) return st;
  last_ping_ns_ = clock_.now_ns();
  pinged_ = true;

  std::optional<RangeReading> r = timer.on_trigger(last_ping_ns_, *level);
  // At most rise + fall time-outs; each read_edge waits for the rest of the current phase.
  for (int guard = 0; !r && guard < 16; ++guard) {
    const core::Nanos wait = timer.deadline_ns() - clock_.now_ns();
    core::Result<EdgeEvent> e = s.echo->read_edge(wait > 0 ? wait : 0);
    if (e.ok()) {
      r = timer.on_edge(*e);
    } else if (e.error().code == ErrorCode::kWouldBlock) {
      // Time-out on the edge wait: judge at the phase deadline (the clock may be a test's).
      r = timer.on_timeout(std::max(clock_.now_ns(), timer.deadline_ns()));
    } else {
      return e.error();
    }
  }
  if (!r) r = RangeReading{0, RangeStatus::kFault, clock_.now_ns()};
  if (r->status == RangeStatus::kFault) ++faults_[i];
  if (r->status == RangeStatus::kNoEcho) ++no_echo_[i];
  readings_[i] = *r;
  return {};
}

}  // namespace ge::hal::linux_hal
