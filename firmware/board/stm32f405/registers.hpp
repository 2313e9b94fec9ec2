#pragma once
// STM32F405 register addresses and bits used by this board, from RM0090 (rev 19): memory
// map (2.3), RCC (7.3), GPIO (8.4), USART (30.6), TIM2-5 (18.4), TIM1/8 (17.4), I2C
// (27.6), bxCAN (32.9), IWDG (21.4), FLASH (3.9). Only what the drivers touch.

#include <cstdint>

namespace ge::board {

[[nodiscard]] inline volatile std::uint32_t& reg(std::uint32_t address) noexcept {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

// Reads a register for its side effect (e.g. SR2 to clear I2C ADDR). A cast of the volatile
// lvalue to void would not read it.
inline void read_for_effect(std::uint32_t address) noexcept {
  [[maybe_unused]] const std::uint32_t v = reg(address);
}

namespace addr {
inline constexpr std::uint32_t kTim2 = 0x4000'0000;
inline constexpr std::uint32_t kTim3 = 0x4000'0400;
inline constexpr std::uint32_t kTim4 = 0x4000'0800;
inline constexpr std::uint32_t kIwdg = 0x4000'3000;
inline constexpr std::uint32_t kI2c1 = 0x4000'5400;
inline constexpr std::uint32_t kCan1 = 0x4000'6400;
inline constexpr std::uint32_t kPwr = 0x4000'7000;
inline constexpr std::uint32_t kTim8 = 0x4001'0400;
inline constexpr std::uint32_t kUsart1 = 0x4001'1000;
inline constexpr std::uint32_t kGpioA = 0x4002'0000;
inline constexpr std::uint32_t kGpioB = 0x4002'0400;
inline constexpr std::uint32_t kGpioC = 0x4002'0800;
inline constexpr std::uint32_t kRcc = 0x4002'3800;
inline constexpr std::uint32_t kFlash = 0x4002'3C00;
inline constexpr std::uint32_t kScbCpacr = 0xE000'ED88;
inline constexpr std::uint32_t kScbAircr = 0xE000'ED0C;
inline constexpr std::uint32_t kNvicIser = 0xE000'E100;
}  // namespace addr

namespace rcc {
inline constexpr std::uint32_t kCr = addr::kRcc + 0x00;
inline constexpr std::uint32_t kPllcfgr = addr::kRcc + 0x04;
inline constexpr std::uint32_t kCfgr = addr::kRcc + 0x08;
inline constexpr std::uint32_t kAhb1enr = addr::kRcc + 0x30;
inline constexpr std::uint32_t kApb1enr = addr::kRcc + 0x40;
inline constexpr std::uint32_t kApb2enr = addr::kRcc + 0x44;
inline constexpr std::uint32_t kCsr = addr::kRcc + 0x74;
inline constexpr std::uint32_t kCrHsirdy = 1u << 1;
inline constexpr std::uint32_t kCrHseon = 1u << 16, kCrHserdy = 1u << 17;
inline constexpr std::uint32_t kCrPllon = 1u << 24, kCrPllrdy = 1u << 25;
// CSR reset flags (bit 24 RMVF clears them).
inline constexpr std::uint32_t kCsrRmvf = 1u << 24, kCsrBorrstf = 1u << 25, kCsrPinrstf = 1u << 26,
                               kCsrPorrstf = 1u << 27, kCsrSftrstf = 1u << 28,
                               kCsrIwdgrstf = 1u << 29, kCsrWwdgrstf = 1u << 30,
                               kCsrLpwrrstf = 1u << 31;
}  // namespace rcc

namespace gpio {  // offsets within a port
inline constexpr std::uint32_t kModer = 0x00, kOtyper = 0x04, kOspeedr = 0x08, kPupdr = 0x0C,
                               kIdr = 0x10, kOdr = 0x14, kBsrr = 0x18, kAfrl = 0x20, kAfrh = 0x24;
}  // namespace gpio

namespace usart {
inline constexpr std::uint32_t kSr = 0x00, kDr = 0x04, kBrr = 0x08, kCr1 = 0x0C;
inline constexpr std::uint32_t kSrOre = 1u << 3, kSrRxne = 1u << 5, kSrTxe = 1u << 7;
inline constexpr std::uint32_t kCr1Re = 1u << 2, kCr1Te = 1u << 3, kCr1Rxneie = 1u << 5,
                               kCr1Txeie = 1u << 7, kCr1Ue = 1u << 13;
}  // namespace usart

namespace tim {
inline constexpr std::uint32_t kCr1 = 0x00, kSmcr = 0x08, kDier = 0x0C, kSr = 0x10, kEgr = 0x14,
                               kCcmr1 = 0x18, kCcmr2 = 0x1C, kCcer = 0x20, kCnt = 0x24, kPsc = 0x28,
                               kArr = 0x2C, kCcr1 = 0x34, kBdtr = 0x44;
}  // namespace tim

namespace i2c {
inline constexpr std::uint32_t kCr1 = 0x00, kCr2 = 0x04, kDr = 0x10, kSr1 = 0x14, kSr2 = 0x18,
                               kCcr = 0x1C, kTrise = 0x20;
inline constexpr std::uint32_t kCr1Pe = 1u << 0, kCr1Start = 1u << 8, kCr1Stop = 1u << 9,
                               kCr1Ack = 1u << 10, kCr1Swrst = 1u << 15;
inline constexpr std::uint32_t kSr1Sb = 1u << 0, kSr1Addr = 1u << 1, kSr1Btf = 1u << 2,
                               kSr1Rxne = 1u << 6, kSr1Txe = 1u << 7, kSr1Af = 1u << 10;
}  // namespace i2c

namespace can {
inline constexpr std::uint32_t kMcr = 0x000, kMsr = 0x004, kTsr = 0x008, kRf0r = 0x00C,
                               kBtr = 0x01C, kTi0r = 0x180, kTdt0r = 0x184, kTdl0r = 0x188,
                               kTdh0r = 0x18C, kRi0r = 0x1B0, kRdt0r = 0x1B4, kRdl0r = 0x1B8,
                               kRdh0r = 0x1BC, kFmr = 0x200, kFm1r = 0x204, kFs1r = 0x20C,
                               kFfa1r = 0x214, kFa1r = 0x21C, kF0r1 = 0x240, kF0r2 = 0x244;
inline constexpr std::uint32_t kMcrInrq = 1u << 0, kMcrAbom = 1u << 6, kMsrInak = 1u << 0,
                               kTsrTme0 = 1u << 26, kTirTxrq = 1u << 0, kRf0rRfom = 1u << 5;
}  // namespace can

namespace iwdg {
inline constexpr std::uint32_t kKr = addr::kIwdg + 0x00, kPr = addr::kIwdg + 0x04,
                               kRlr = addr::kIwdg + 0x08;
}  // namespace iwdg

}  // namespace ge::board
