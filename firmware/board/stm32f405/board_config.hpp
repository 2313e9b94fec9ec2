#pragma once
// This board's wiring and clocks as data (STYLE: wiring is data, never #ifdef in logic).
// Pins fit the Olimex STM32-H405 / Feather STM32F405 headers; change them here only.

#include <cstdint>

namespace ge::board {

struct Pin {
  std::uint32_t port;  // GPIO base address
  std::uint8_t pin;
};

inline constexpr std::uint32_t kHseHz = 8'000'000;   // H405 crystal (Feather: 12 MHz, PLLM 12)
inline constexpr std::uint32_t kHostBaud = 230'400;  // USART1, PA9 TX / PA10 RX, AF7
inline constexpr std::uint32_t kCanBitrate = 500'000;
// The timer input clock of QEMU's STM32F405 (netduinoplus2) TIM2-TIM5 models: a fixed
// 1 GHz of emulated time, whatever RCC says (QEMU 7.2 models no RCC). Used only when the
// clock tree finds no RCC (drivers.cpp, init_clock_tree), so emulated microseconds stay
// microseconds.
inline constexpr std::uint32_t kEmulatorTimerClockHz = 1'000'000'000;

// HC-SR04 x4: echo on TIM2 CH1..CH4 (PA0..PA3, AF1, both-edge capture), trigger PB0..PB3.
inline constexpr std::uint8_t kRangerCount = 4;
inline constexpr std::uint8_t kEchoPins[kRangerCount] = {0, 1, 2, 3};       // port A
inline constexpr std::uint8_t kTriggerPins[kRangerCount] = {0, 1, 12, 13};  // port B

// Motors: TIM3 CH1/CH2 PWM (PA6/PA7, AF2) at 20 kHz, direction PC0/PC1.
// Encoders: left TIM4 (PB6/PB7, AF2), right TIM8 (PC6/PC7, AF3), x4 quadrature.
inline constexpr std::uint32_t kPwmHz = 20'000;
// MPU-6050 on I2C1 PB8 SCL / PB9 SDA (AF4), 400 kHz.
inline constexpr std::uint32_t kI2cHz = 400'000;
// E-stop: PC13, normally-closed loop to ground, pulled up: a pressed button or a cut wire
// reads high, so "high" is the stop state.
inline constexpr Pin kEstopPin{0x4002'0800, 13};
// bxCAN1 on PA11 RX / PA12 TX (AF9).

// Robot data for the speed loops: 65 mm wheels, 1320 counts per wheel revolution.
inline constexpr std::int32_t kMmPerCountQ16 = 10138;

}  // namespace ge::board
