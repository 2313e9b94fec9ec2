#include "hal/linux/zlac_motor_controller.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ge::hal::linux_hal {

namespace {
using core::ErrorCode;
using core::make_error;
}  // namespace

ZlacMotorController::ZlacMotorController(ModbusRtuLink& link, const core::Clock& clock,
                                         const ZlacConfig& config)
    : link_(link), clock_(clock), config_(config) {}

std::int32_t ZlacMotorController::mm_s_to_rpm(Side side, double mm_s) const noexcept {
  const double rpm = mm_s * 60.0 / (2.0 * std::numbers::pi * config_.wheel_radius_mm);
  const auto r = static_cast<std::int32_t>(std::lround(rpm));
  return config_.inverted[static_cast<std::size_t>(side)] ? -r : r;
}

double ZlacMotorController::rpm_to_mm_s(Side side, double rpm) const noexcept {
  const double mm_s = rpm * 2.0 * std::numbers::pi * config_.wheel_radius_mm / 60.0;
  return config_.inverted[static_cast<std::size_t>(side)] ? -mm_s : mm_s;
}

core::Status ZlacMotorController::note(core::Status s) noexcept {
  if (!s.ok()) ++counters_.link_errors;
  return s;
}

void ZlacMotorController::command_stop() noexcept {
  ++counters_.stops_commanded;
  const std::array<std::uint16_t, 2> zero{0, 0};
  (void)note(link_.write_registers(zlac::kRegTargetSpeedLeft, zero));
}

core::Status ZlacMotorController::enable() {
  const double mm_per_rev = 2.0 * std::numbers::pi * config_.wheel_radius_mm;
  const double accel_rpm_s = config_.max_accel_mm_s2 * 60.0 / mm_per_rev;
  const double decel_rpm_s = config_.max_decel_mm_s2 * 60.0 / mm_per_rev;
  const std::uint16_t accel_ms = zlac::ramp_time_ms(accel_rpm_s);
  const std::uint16_t decel_ms = zlac::ramp_time_ms(decel_rpm_s);
  const std::array<std::uint16_t, 4> ramps{accel_ms, accel_ms, decel_ms, decel_ms};
  const std::array<std::uint16_t, 2> zero{0, 0};
  if (core::Status s = note(link_.write_register(zlac::kRegControlMode, zlac::kModeVelocity));
      !s.ok())
    return s;
  if (core::Status s = note(link_.write_registers(zlac::kRegAccelTimeLeft, ramps)); !s.ok())
    return s;
  if (core::Status s = note(link_.write_registers(zlac::kRegTargetSpeedLeft, zero)); !s.ok())
    return s;
  if (core::Status s = note(link_.write_register(zlac::kRegControlWord, zlac::kCmdEnable)); !s.ok())
    return s;
  enabled_ = true;
  estopped_ = false;
  core::Result<MotorState> st = state();
  if (!st.ok()) return st.error();
  if (st->faults[0] != kMotorFaultNone || st->faults[1] != kMotorFaultNone) {
    enabled_ = false;
    return make_error(
        ErrorCode::kDeviceFault,
        "ZLAC8015D reports a fault code: clear_faults() first (see state().raw_fault)");
  }
  return {};
}

core::Status ZlacMotorController::disable() noexcept {
  enabled_ = false;
  const std::array<std::uint16_t, 2> zero{0, 0};
  core::Status s = note(link_.write_registers(zlac::kRegTargetSpeedLeft, zero));
  core::Status t = note(link_.write_register(zlac::kRegControlWord, zlac::kCmdStop));
  return s.ok() ? t : s;
}

core::Status ZlacMotorController::estop() noexcept {
  enabled_ = false;
  estopped_ = true;
  return note(link_.write_register(zlac::kRegControlWord, zlac::kCmdEstop));
}

core::Status ZlacMotorController::clear_faults() {
  last_fault_ = {0, 0};
  return note(link_.write_register(zlac::kRegControlWord, zlac::kCmdClearFault));
}

core::Status ZlacMotorController::set_velocity(const MotorCommand& cmd) noexcept {
  if (estopped_) return make_error(ErrorCode::kStopped, "ZLAC8015D e-stopped: enable() to resume");
  if (!enabled_) return make_error(ErrorCode::kStopped, "ZLAC8015D not enabled");
  if (last_fault_[0] != 0 || last_fault_[1] != 0) {
    command_stop();
    return make_error(ErrorCode::kDeviceFault,
                      "ZLAC8015D in fault: stopped; clear_faults() and enable()");
  }
  const double vmax = config_.max_speed_mm_s;
  const std::array<std::uint16_t, 2> rpm{
      zlac::rpm_register(mm_s_to_rpm(Side::kLeft, std::clamp<double>(cmd.left_mm_s, -vmax, vmax))),
      zlac::rpm_register(
          mm_s_to_rpm(Side::kRight, std::clamp<double>(cmd.right_mm_s, -vmax, vmax)))};
  const core::Status s = note(link_.write_registers(zlac::kRegTargetSpeedLeft, rpm));
  if (!s.ok() && s.error().code != ErrorCode::kDeviceFault) command_stop();  // best effort
  return s;
}

core::Result<MotorState> ZlacMotorController::state() noexcept {
  std::array<std::uint16_t, zlac::kStatusRegisters> regs{};
  if (const core::Status s = note(link_.read_registers(zlac::kRegFaultLeft, regs)); !s.ok()) {
    return s.error();
  }
  zlac::Status z;
  (void)zlac::decode_status(regs, z);
  MotorState st;
  st.stamp_ns = clock_.now_ns();
  bool new_fault = false;
  for (std::size_t i = 0; i < 2; ++i) {
    const auto side = static_cast<Side>(i);
    st.velocity_mm_s[i] =
        static_cast<std::int32_t>(std::lround(rpm_to_mm_s(side, z.speed_0p1rpm[i] / 10.0)));
    st.encoder_counts[i] =
        config_.inverted[i] ? -static_cast<std::int64_t>(z.encoder_counts[i]) : z.encoder_counts[i];
    st.raw_fault[i] = z.fault[i];
    st.faults[i] = zlac::to_motor_faults(z.fault[i]);
    if (estopped_) st.faults[i] |= kMotorFaultEstop;
    if (z.fault[i] != 0 && last_fault_[i] == 0) new_fault = true;
    last_fault_[i] = z.fault[i];
  }
  if (new_fault) {
    ++counters_.fault_reports;
    command_stop();
  }
  st.enabled = enabled_;
  return st;
}

}  // namespace ge::hal::linux_hal
