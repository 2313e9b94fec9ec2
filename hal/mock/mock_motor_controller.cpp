#include "hal/mock/mock_motor_controller.hpp"

#include <cmath>

namespace ge::hal::mock {

using core::ErrorCode;
using core::make_error;
using core::Status;

MockMotorController::MockMotorController(const core::Clock& clock, MockMotorConfig config) noexcept
    : clock_(clock), config_(config), model_ns_(clock.now_ns()) {}

Status MockMotorController::enable() {
  if (command_faults_.disconnected()) return injected_disconnect();
  advance();
  estopped_ = false;
  for (auto& bits : faults_) bits &= ~static_cast<std::uint32_t>(kMotorFaultEstop);
  enabled_ = true;
  return Status::ok_status();
}

Status MockMotorController::disable() noexcept {
  if (command_faults_.disconnected()) return injected_disconnect();
  advance();
  enabled_ = false;
  last_command_ = {};
  return Status::ok_status();
}

Status MockMotorController::set_velocity(const MotorCommand& cmd) noexcept {
  const FaultAction fault = command_faults_.on_call();
  if (fault.disconnected) return injected_disconnect();
  if (!enabled_) {
    return make_error(ErrorCode::kStopped,
                      estopped_ ? "MockMotorController::set_velocity: e-stopped; call enable()"
                                : "MockMotorController::set_velocity: not enabled; call enable()");
  }
  if (faulted()) {
    return make_error(ErrorCode::kDeviceFault,
                      "MockMotorController::set_velocity: fault bits set; read state(), then "
                      "clear_faults()");
  }
  if (fault.error != ErrorCode::kOk) return injected_error(fault.error);
  // A dropped command is lost on the link: the caller cannot tell, the motors never see it.
  if (fault.drop) return Status::ok_status();
  advance();
  last_command_ = cmd;
  ++command_count_;
  return Status::ok_status();
}

Status MockMotorController::estop() noexcept {
  if (command_faults_.disconnected()) return injected_disconnect();
  advance();
  estopped_ = true;
  enabled_ = false;
  last_command_ = {};
  velocity_mm_s_ = {};  // no ramp: the brake holds at once
  for (auto& bits : faults_) bits |= kMotorFaultEstop;
  return Status::ok_status();
}

Status MockMotorController::clear_faults() {
  if (command_faults_.disconnected()) return injected_disconnect();
  advance();
  // The e-stop bit reflects the latch, which only enable() releases.
  const std::uint32_t keep = estopped_ ? static_cast<std::uint32_t>(kMotorFaultEstop) : 0u;
  for (auto& bits : faults_) bits &= keep;
  raw_fault_ = {};
  return Status::ok_status();
}

void MockMotorController::inject_fault(Side side, std::uint32_t fault_bits,
                                       std::uint32_t raw_code) noexcept {
  advance();
  const auto i = static_cast<std::size_t>(side);
  faults_[i] |= fault_bits;
  raw_fault_[i] = raw_code;
}

core::Result<MotorState> MockMotorController::state() noexcept {
  const FaultAction fault = state_faults_.on_call();
  if (fault.disconnected) return injected_disconnect();
  if (fault.error != ErrorCode::kOk) return injected_error(fault.error);
  if (fault.drop) {
    return make_error(ErrorCode::kWouldBlock,
                      "MockMotorController::state: reply dropped (injected)");
  }
  advance();
  if (!(fault.stuck && delivered_)) {
    MotorState s;
    for (std::size_t i = 0; i < 2; ++i) {
      s.velocity_mm_s[i] = static_cast<std::int32_t>(std::lround(velocity_mm_s_[i]));
      s.encoder_counts[i] =
          std::llround(travel_mm_[i] * static_cast<double>(config_.counts_per_m) / 1000.0);
    }
    s.faults = faults_;
    s.raw_fault = raw_fault_;
    s.enabled = enabled_;
    delivered_ = s;
  }
  MotorState out = *delivered_;
  out.stamp_ns = clock_.now_ns() - fault.lag_ns;
  return out;
}

bool MockMotorController::faulted() const noexcept {
  const std::uint32_t mask = ~static_cast<std::uint32_t>(kMotorFaultEstop);
  return ((faults_[0] | faults_[1]) & mask) != 0;
}

double MockMotorController::target_mm_s(std::size_t side) const noexcept {
  // A faulted or released controller stops driving; the motors coast down.
  if (!enabled_ || faulted()) return 0.0;
  return static_cast<double>(side == 0 ? last_command_.left_mm_s : last_command_.right_mm_s);
}

void MockMotorController::advance() noexcept {
  const core::Nanos now_ns = clock_.now_ns();
  // No early return on dt == 0: the echo model must pick up a command given this instant.
  const core::Nanos dt_ns = now_ns > model_ns_ ? now_ns - model_ns_ : 0;
  model_ns_ = now_ns;
  const double dt_s = static_cast<double>(dt_ns) / static_cast<double>(core::kNanosPerSecond);
  for (std::size_t i = 0; i < 2; ++i) {
    const double target = target_mm_s(i);
    if (config_.time_constant_ns <= 0) {
      velocity_mm_s_[i] = target;
      travel_mm_[i] += target * dt_s;
      continue;
    }
    // v(t) = c + (v0 - c) e^(-t/tau); travel is its integral over [0, dt].
    const double tau_s =
        static_cast<double>(config_.time_constant_ns) / static_cast<double>(core::kNanosPerSecond);
    const double decay = std::exp(-dt_s / tau_s);
    const double v0 = velocity_mm_s_[i];
    travel_mm_[i] += target * dt_s + (v0 - target) * tau_s * (1.0 - decay);
    velocity_mm_s_[i] = target + (v0 - target) * decay;
  }
}

}  // namespace ge::hal::mock
