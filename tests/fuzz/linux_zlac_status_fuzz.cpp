// Fuzz target: any register values in a ZLAC8015D status block decode without undefined
// behaviour, map onto known MotorFault bits, and re-encode to the same registers.

#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "hal/linux/zlac8015d_registers.hpp"
#include "hal/motor_controller.hpp"

namespace z = ge::hal::zlac;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::uint16_t regs[z::kStatusRegisters] = {};
  const std::size_t n = size / 2 < z::kStatusRegisters ? size / 2 : z::kStatusRegisters;
  for (std::size_t i = 0; i < n; ++i) {
    regs[i] = static_cast<std::uint16_t>(data[2 * i] | (data[2 * i + 1] << 8));
  }
  z::Status s;
  const bool ok = z::decode_status({regs, n}, s);
  if (ok != (n == z::kStatusRegisters)) std::abort();
  if (!ok) return 0;
  const auto back = z::encode_status(s);
  for (std::size_t i = 0; i < z::kStatusRegisters; ++i) {
    if (back[i] != regs[i]) std::abort();
  }
  constexpr std::uint32_t kKnown =
      ge::hal::kMotorFaultOverCurrent | ge::hal::kMotorFaultOverVoltage |
      ge::hal::kMotorFaultUnderVoltage | ge::hal::kMotorFaultOverTemperature |
      ge::hal::kMotorFaultEncoder | ge::hal::kMotorFaultOther;
  for (std::uint16_t f : s.fault) {
    const std::uint32_t m = z::to_motor_faults(f);
    if ((m & ~kKnown) != 0 || ((f != 0) != (m != 0))) std::abort();
  }
  return 0;
}
