#include "hal/linux/zlac8015d_registers.hpp"

#include <algorithm>
#include <cmath>

#include "hal/motor_controller.hpp"

namespace ge::hal::zlac {

std::uint32_t to_motor_faults(std::uint16_t f) noexcept {
  std::uint32_t m = kMotorFaultNone;
  if ((f & kFaultOverVoltage) != 0) m |= kMotorFaultOverVoltage;
  if ((f & kFaultUnderVoltage) != 0) m |= kMotorFaultUnderVoltage;
  if ((f & (kFaultOverCurrent | kFaultOverload | kFaultCurrentOutOfTolerance)) != 0) {
    m |= kMotorFaultOverCurrent;
  }
  if ((f & (kFaultEncoderOutOfTolerance | kFaultHall | kFaultSpeedOutOfTolerance)) != 0) {
    m |= kMotorFaultEncoder;
  }
  if ((f & kFaultMotorOverTemperature) != 0) m |= kMotorFaultOverTemperature;
  if ((f & (kFaultReferenceVoltage | kFaultEeprom | 0xF800)) != 0) m |= kMotorFaultOther;
  return m;
}

std::int16_t as_signed(std::uint16_t reg) noexcept {
  return static_cast<std::int16_t>(reg);
}

bool decode_status(std::span<const std::uint16_t> r, Status& out) noexcept {
  if (r.size() < kStatusRegisters) return false;
  out.fault = {r[0], r[1]};
  const auto join = [](std::uint16_t hi, std::uint16_t lo) {
    return static_cast<std::int32_t>(static_cast<std::uint32_t>(hi) << 16 | lo);
  };
  out.encoder_counts = {join(r[2], r[3]), join(r[4], r[5])};
  out.speed_0p1rpm = {as_signed(r[6]), as_signed(r[7])};
  return true;
}

std::array<std::uint16_t, kStatusRegisters> encode_status(const Status& s) noexcept {
  const auto hi = [](std::int32_t v) {
    return static_cast<std::uint16_t>(static_cast<std::uint32_t>(v) >> 16);
  };
  const auto lo = [](std::int32_t v) {
    return static_cast<std::uint16_t>(static_cast<std::uint32_t>(v) & 0xFFFF);
  };
  return {s.fault[0],
          s.fault[1],
          hi(s.encoder_counts[0]),
          lo(s.encoder_counts[0]),
          hi(s.encoder_counts[1]),
          lo(s.encoder_counts[1]),
          static_cast<std::uint16_t>(
              static_cast<std::int16_t>(std::clamp(s.speed_0p1rpm[0], -32768, 32767))),
          static_cast<std::uint16_t>(
              static_cast<std::int16_t>(std::clamp(s.speed_0p1rpm[1], -32768, 32767)))};
}

std::uint16_t rpm_register(std::int32_t rpm) noexcept {
  return static_cast<std::uint16_t>(static_cast<std::int16_t>(std::clamp(rpm, -32768, 32767)));
}

std::uint16_t ramp_time_ms(double rpm_per_s) noexcept {
  if (!(rpm_per_s > 0.0)) return kMaxRampMs;
  const double ms = std::round(kAccelReferenceRpm / rpm_per_s * 1000.0);
  return static_cast<std::uint16_t>(std::clamp(ms, 1.0, static_cast<double>(kMaxRampMs)));
}

}  // namespace ge::hal::zlac
