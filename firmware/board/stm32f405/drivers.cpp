#include "firmware/board/stm32f405/drivers.hpp"

#include "firmware/board/stm32f405/board_config.hpp"
#include "firmware/board/stm32f405/registers.hpp"

namespace ge::board {

namespace {

enum class Mode : std::uint32_t { kInput = 0, kOutput = 1, kAlternate = 2 };
enum class Pull : std::uint32_t { kNone = 0, kUp = 1, kDown = 2 };

void configure_pin(std::uint32_t port, std::uint8_t pin, Mode mode, std::uint32_t af = 0,
                   Pull pull = Pull::kNone, bool open_drain = false) noexcept {
  const std::uint32_t two = 2u * pin;
  reg(port + gpio::kModer) =
      (reg(port + gpio::kModer) & ~(3u << two)) | (static_cast<std::uint32_t>(mode) << two);
  reg(port + gpio::kPupdr) =
      (reg(port + gpio::kPupdr) & ~(3u << two)) | (static_cast<std::uint32_t>(pull) << two);
  reg(port + gpio::kOspeedr) |= 2u << two;  // fast: PWM and I2C edges
  if (open_drain)
    reg(port + gpio::kOtyper) |= 1u << pin;
  else
    reg(port + gpio::kOtyper) &= ~(1u << pin);
  const std::uint32_t afr = pin < 8 ? gpio::kAfrl : gpio::kAfrh;
  const std::uint32_t four = 4u * (pin & 7u);
  reg(port + afr) = (reg(port + afr) & ~(0xFu << four)) | (af << four);
}

void nvic_enable(std::uint32_t irq) noexcept {
  reg(addr::kNvicIser + 4 * (irq / 32)) = 1u << (irq % 32);
}

}  // namespace

Clocks init_clock_tree() noexcept {
  Clocks c;
  // RCC_CR resets to HSION | HSIRDY (RM0090 7.3.1) and the core is running on HSI when this
  // executes, so on silicon HSIRDY always reads set. Zero means nothing answers at RCC:
  // QEMU's netduinoplus2, whose timer models count at their own fixed clock.
  if ((reg(rcc::kCr) & rcc::kCrHsirdy) == 0) {
    c.rcc_present = false;
    c.tim_apb1_hz = kEmulatorTimerClockHz;
    c.tim_apb2_hz = kEmulatorTimerClockHz;
    return c;
  }
  reg(rcc::kApb1enr) |= 1u << 28;  // PWR
  reg(rcc::kCr) |= rcc::kCrHseon;
  // Bounded waits: ~1e5 polls is several ms at 16 MHz, far past a crystal's start-up time.
  std::uint32_t n = 0;
  while ((reg(rcc::kCr) & rcc::kCrHserdy) == 0 && ++n < 100'000) {
  }
  if ((reg(rcc::kCr) & rcc::kCrHserdy) == 0) return c;  // no crystal: stay on HSI
  // PLLM = HSE MHz (1 MHz VCO input), PLLN 336, PLLP /2 -> 168 MHz, PLLQ 7 -> 48 MHz, HSE src.
  reg(rcc::kPllcfgr) = (kHseHz / 1'000'000) | (336u << 6) | (0u << 16) | (1u << 22) | (7u << 24);
  reg(rcc::kCr) |= rcc::kCrPllon;
  n = 0;
  while ((reg(rcc::kCr) & rcc::kCrPllrdy) == 0 && ++n < 100'000) {
  }
  if ((reg(rcc::kCr) & rcc::kCrPllrdy) == 0) return c;
  // 5 wait states at 168 MHz, 3.3 V (RM0090 table 10); caches and prefetch on.
  reg(addr::kFlash) = 5u | (1u << 8) | (1u << 9) | (1u << 10);
  // AHB /1, APB1 /4 (PPRE1 = 101), APB2 /2 (PPRE2 = 100), SYSCLK = PLL (SW = 10).
  reg(rcc::kCfgr) = (5u << 10) | (4u << 13) | 2u;
  n = 0;
  while (((reg(rcc::kCfgr) >> 2) & 3u) != 2u && ++n < 100'000) {
  }
  if (((reg(rcc::kCfgr) >> 2) & 3u) != 2u) return c;
  c.sysclk_hz = 168'000'000;
  c.pclk1_hz = 42'000'000;
  c.pclk2_hz = 84'000'000;
  c.tim_apb1_hz = 84'000'000;
  c.tim_apb2_hz = 168'000'000;
  c.hse_pll = true;
  return c;
}

proto::ResetCause read_and_clear_reset_cause() noexcept {
  const std::uint32_t csr = reg(rcc::kCsr);
  reg(rcc::kCsr) = csr | rcc::kCsrRmvf;
  // Most specific first: a watchdog reset also sets PINRSTF (the reset pulse drives NRST).
  if (csr & rcc::kCsrIwdgrstf) return proto::ResetCause::kIndependentWatchdog;
  if (csr & rcc::kCsrWwdgrstf) return proto::ResetCause::kWindowWatchdog;
  if (csr & rcc::kCsrLpwrrstf) return proto::ResetCause::kLowPower;
  if (csr & rcc::kCsrSftrstf) return proto::ResetCause::kSoftware;
  if (csr & rcc::kCsrPorrstf) return proto::ResetCause::kPowerOn;
  if (csr & rcc::kCsrBorrstf) return proto::ResetCause::kBrownOut;
  if (csr & rcc::kCsrPinrstf) return proto::ResetCause::kPin;
  return proto::ResetCause::kUnknown;
}

// ---- TIM2: microseconds and echo capture ----

void Tim2MicrosAndCapture::init(const Clocks& c) noexcept {
  reg(rcc::kApb1enr) |= 1u << 0;
  reg(rcc::kAhb1enr) |= 1u << 0;
  for (const std::uint8_t pin : kEchoPins) configure_pin(addr::kGpioA, pin, Mode::kAlternate, 1);
  const std::uint32_t t = addr::kTim2;
  reg(t + tim::kPsc) = c.tim_apb1_hz / 1'000'000 - 1;
  reg(t + tim::kArr) = 0xFFFF'FFFF;
  // CCxS = 01 (input on TIx), ICxF = 0011 (8 samples: rejects ringing on long echo wires).
  reg(t + tim::kCcmr1) = (1u << 0) | (3u << 4) | (1u << 8) | (3u << 12);
  reg(t + tim::kCcmr2) = (1u << 0) | (3u << 4) | (1u << 8) | (3u << 12);
  // CCxE + CCxP + CCxNP for each channel: capture on both edges.
  reg(t + tim::kCcer) = 0xBBBBu;
  reg(t + tim::kDier) = 0x1Eu;  // CC1IE..CC4IE
  reg(t + tim::kEgr) = 1u;      // load PSC
  reg(t + tim::kCr1) = 1u;      // CEN
  nvic_enable(28);
}

std::uint32_t Tim2MicrosAndCapture::now_us() const noexcept {
  return reg(addr::kTim2 + tim::kCnt);
}

void Tim2MicrosAndCapture::busy_wait_us(std::uint32_t us) const noexcept {
  const std::uint32_t start = now_us();
  while (now_us() - start < us) {
  }
}

void Tim2MicrosAndCapture::on_irq() noexcept {
  const std::uint32_t sr = reg(addr::kTim2 + tim::kSr);
  const std::uint32_t idr = reg(addr::kGpioA + gpio::kIdr);
  for (std::uint32_t ch = 0; ch < 4; ++ch) {
    if ((sr & (2u << ch)) == 0) continue;
    // Reading CCRx clears CCxIF. The pin level right after the edge tells its direction
    // (echo pulses are >= 117 us, far longer than the ISR latency).
    const std::uint32_t stamp = reg(addr::kTim2 + tim::kCcr1 + 4 * ch);
    EdgeRing& r = rings_[ch];
    const std::uint32_t h = r.head.load(std::memory_order_relaxed);
    if (h - r.tail.load(std::memory_order_acquire) < r.edges.size()) {
      r.edges[h % r.edges.size()] = {stamp, ((idr >> kEchoPins[ch]) & 1u) != 0};
      r.head.store(h + 1, std::memory_order_release);
    }
  }
}

bool Tim2MicrosAndCapture::pop_edge(std::uint8_t channel, firmware::CaptureEdge& out) noexcept {
  if (channel >= rings_.size()) return false;
  EdgeRing& r = rings_[channel];
  const std::uint32_t t = r.tail.load(std::memory_order_relaxed);
  if (r.head.load(std::memory_order_acquire) == t) return false;
  out = r.edges[t % r.edges.size()];
  r.tail.store(t + 1, std::memory_order_release);
  return true;
}

void RangerTriggers::init() noexcept {
  reg(rcc::kAhb1enr) |= 1u << 1;
  for (const std::uint8_t pin : kTriggerPins) configure_pin(addr::kGpioB, pin, Mode::kOutput);
}

void RangerTriggers::pulse(std::uint8_t channel) noexcept {
  if (channel >= kRangerCount) return;
  const std::uint32_t bit = 1u << kTriggerPins[channel];
  reg(addr::kGpioB + gpio::kBsrr) = bit;
  clock_.busy_wait_us(11);  // >= 10 us (HC-SR04 datasheet)
  reg(addr::kGpioB + gpio::kBsrr) = bit << 16;
}

// ---- USART1 ----

void UartLink::init(const Clocks& c, std::uint32_t baud) noexcept {
  reg(rcc::kApb2enr) |= 1u << 4;
  reg(rcc::kAhb1enr) |= 1u << 0;
  configure_pin(addr::kGpioA, 9, Mode::kAlternate, 7);
  configure_pin(addr::kGpioA, 10, Mode::kAlternate, 7, Pull::kUp);
  const std::uint32_t u = addr::kUsart1;
  reg(u + usart::kBrr) = (c.pclk2_hz + baud / 2) / baud;  // oversampling by 16: USARTDIV * 16
  reg(u + usart::kCr1) = usart::kCr1Ue | usart::kCr1Te | usart::kCr1Re | usart::kCr1Rxneie;
  nvic_enable(37);
}

void UartLink::on_irq() noexcept {
  const std::uint32_t u = addr::kUsart1;
  const std::uint32_t sr = reg(u + usart::kSr);
  if (sr & (usart::kSrRxne | usart::kSrOre)) {
    const auto b = static_cast<std::uint8_t>(reg(u + usart::kDr));  // SR then DR clears ORE
    if ((sr & usart::kSrOre) != 0 || !rx_.push(b))
      overruns_.fetch_add(1, std::memory_order_relaxed);
  }
  if ((sr & usart::kSrTxe) && (reg(u + usart::kCr1) & usart::kCr1Txeie)) {
    std::uint8_t b = 0;
    if (tx_.pop(b))
      reg(u + usart::kDr) = b;
    else
      reg(u + usart::kCr1) &= ~usart::kCr1Txeie;
  }
}

std::size_t UartLink::read(std::span<std::uint8_t> buf) noexcept {
  std::size_t n = 0;
  while (n < buf.size() && rx_.pop(buf[n])) ++n;
  return n;
}

std::size_t UartLink::write(std::span<const std::uint8_t> bytes) noexcept {
  std::size_t n = 0;
  while (n < bytes.size() && tx_.push(bytes[n])) ++n;
  reg(addr::kUsart1 + usart::kCr1) |= usart::kCr1Txeie;
  // Also feed DR while TXE reads set. On silicon this moves a byte or two (TXE clears as DR
  // fills) and the TXE interrupt sends the rest. QEMU's USART model transmits synchronously
  // and never raises the TXE interrupt, so there this loop is the transmitter. Interrupts
  // are masked because the ISR is the ring's other consumer.
  __asm volatile("cpsid i" ::: "memory");
  std::uint8_t b = 0;
  while ((reg(addr::kUsart1 + usart::kSr) & usart::kSrTxe) != 0 && tx_.pop(b))
    reg(addr::kUsart1 + usart::kDr) = b;
  __asm volatile("cpsie i" ::: "memory");
  return n;
}

// ---- I2C1 ----

void I2c1::init(const Clocks& c) noexcept {
  clocks_ = c;
  reg(rcc::kApb1enr) |= 1u << 21;
  reg(rcc::kAhb1enr) |= 1u << 1;
  configure_pin(addr::kGpioB, 8, Mode::kAlternate, 4, Pull::kUp, true);
  configure_pin(addr::kGpioB, 9, Mode::kAlternate, 4, Pull::kUp, true);
  const std::uint32_t i = addr::kI2c1;
  reg(i + i2c::kCr1) = i2c::kCr1Swrst;
  reg(i + i2c::kCr1) = 0;
  const std::uint32_t mhz = c.pclk1_hz / 1'000'000;
  reg(i + i2c::kCr2) = mhz;
  reg(i + i2c::kCcr) = (1u << 15) | (c.pclk1_hz / (3 * kI2cHz));  // fast mode, duty 2:1
  reg(i + i2c::kTrise) = mhz * 300 / 1000 + 1;                    // 300 ns rise time
  reg(i + i2c::kCr1) = i2c::kCr1Pe;
  needs_reset_ = false;
}

void I2c1::fail() noexcept {
  reg(addr::kI2c1 + i2c::kCr1) |= i2c::kCr1Stop;
  needs_reset_ = true;
}

bool I2c1::wait_sr1(std::uint32_t mask) noexcept {
  const std::uint32_t start = clock_.now_us();
  while ((reg(addr::kI2c1 + i2c::kSr1) & mask) == 0) {
    if (reg(addr::kI2c1 + i2c::kSr1) & i2c::kSr1Af) {
      reg(addr::kI2c1 + i2c::kSr1) = 0;  // NACK: clear AF
      return false;
    }
    if (clock_.now_us() - start > 2000) return false;  // 2 ms: ~80 bytes at 400 kHz
  }
  return true;
}

bool I2c1::start_and_address(std::uint8_t address_rw) noexcept {
  reg(addr::kI2c1 + i2c::kCr1) |= i2c::kCr1Start;
  if (!wait_sr1(i2c::kSr1Sb)) return false;
  reg(addr::kI2c1 + i2c::kDr) = address_rw;
  return wait_sr1(i2c::kSr1Addr);
}

bool I2c1::write(std::uint8_t address, std::span<const std::uint8_t> bytes) noexcept {
  if (needs_reset_) init(clocks_);
  const std::uint32_t i = addr::kI2c1;
  if (!start_and_address(static_cast<std::uint8_t>(address << 1))) {
    fail();
    return false;
  }
  read_for_effect(i + i2c::kSr2);  // SR1 then SR2 read clears ADDR
  for (const std::uint8_t b : bytes) {
    if (!wait_sr1(i2c::kSr1Txe)) {
      fail();
      return false;
    }
    reg(i + i2c::kDr) = b;
  }
  if (!wait_sr1(i2c::kSr1Btf)) {
    fail();
    return false;
  }
  reg(i + i2c::kCr1) |= i2c::kCr1Stop;
  return true;
}

bool I2c1::write_read(std::uint8_t address, std::span<const std::uint8_t> tx,
                      std::span<std::uint8_t> rx) noexcept {
  if (needs_reset_) init(clocks_);
  const std::uint32_t i = addr::kI2c1;
  if (!start_and_address(static_cast<std::uint8_t>(address << 1))) {
    fail();
    return false;
  }
  read_for_effect(i + i2c::kSr2);
  for (const std::uint8_t b : tx) {
    if (!wait_sr1(i2c::kSr1Txe)) {
      fail();
      return false;
    }
    reg(i + i2c::kDr) = b;
  }
  if (!wait_sr1(i2c::kSr1Btf) || rx.empty()) {
    fail();
    return rx.empty();
  }
  if (!start_and_address(static_cast<std::uint8_t>((address << 1) | 1u))) {
    fail();
    return false;
  }
  // RM0090 27.3.3 reception: NACK and STOP must be set before the last byte's ACK slot.
  // Setting them as soon as the second-to-last byte is in DR leaves 8 SCL periods (20 us)
  // of margin; the main loop has no interrupt that long.
  if (rx.size() == 1) {
    reg(i + i2c::kCr1) &= ~i2c::kCr1Ack;
    read_for_effect(i + i2c::kSr2);
    reg(i + i2c::kCr1) |= i2c::kCr1Stop;
  } else {
    reg(i + i2c::kCr1) |= i2c::kCr1Ack;
    read_for_effect(i + i2c::kSr2);
  }
  for (std::size_t k = 0; k < rx.size(); ++k) {
    if (!wait_sr1(i2c::kSr1Rxne)) {
      fail();
      return false;
    }
    if (rx.size() > 1 && k == rx.size() - 2) {
      reg(i + i2c::kCr1) &= ~i2c::kCr1Ack;
      reg(i + i2c::kCr1) |= i2c::kCr1Stop;
    }
    rx[k] = static_cast<std::uint8_t>(reg(i + i2c::kDr));
  }
  return true;
}

// ---- Motors: TIM3 PWM, TIM4/TIM8 encoders ----

void Drive::init(const Clocks& c) noexcept {
  reg(rcc::kApb1enr) |= (1u << 1) | (1u << 2);  // TIM3, TIM4
  reg(rcc::kApb2enr) |= 1u << 1;                // TIM8
  reg(rcc::kAhb1enr) |= 0x7u;                   // GPIOA..C
  configure_pin(addr::kGpioA, 6, Mode::kAlternate, 2);
  configure_pin(addr::kGpioA, 7, Mode::kAlternate, 2);
  configure_pin(addr::kGpioC, 0, Mode::kOutput);
  configure_pin(addr::kGpioC, 1, Mode::kOutput);
  configure_pin(addr::kGpioB, 6, Mode::kAlternate, 2, Pull::kUp);
  configure_pin(addr::kGpioB, 7, Mode::kAlternate, 2, Pull::kUp);
  configure_pin(addr::kGpioC, 6, Mode::kAlternate, 3, Pull::kUp);
  configure_pin(addr::kGpioC, 7, Mode::kAlternate, 3, Pull::kUp);

  period_ = c.tim_apb1_hz / kPwmHz;
  const std::uint32_t p = addr::kTim3;
  reg(p + tim::kPsc) = 0;
  reg(p + tim::kArr) = period_ - 1;
  // OC1M/OC2M = 110 (PWM mode 1) with preload, so a duty change lands at a period start.
  reg(p + tim::kCcmr1) = (6u << 4) | (1u << 3) | (6u << 12) | (1u << 11);
  reg(p + tim::kCcer) = (1u << 0) | (1u << 4);
  reg(p + tim::kCcr1) = 0;
  reg(p + tim::kCcr1 + 4) = 0;
  reg(p + tim::kEgr) = 1;
  reg(p + tim::kCr1) = (1u << 7) | 1u;  // ARPE, CEN

  for (const std::uint32_t t : {addr::kTim4, addr::kTim8}) {
    reg(t + tim::kArr) = 0xFFFF;
    reg(t + tim::kCcmr1) = (1u << 0) | (3u << 4) | (1u << 8) | (3u << 12);  // TI1, TI2, filtered
    reg(t + tim::kCcer) = 0;
    reg(t + tim::kSmcr) = 3u;  // encoder mode 3: count on both edges of both inputs (x4)
    reg(t + tim::kCr1) = 1u;
  }
}

void Drive::set_duty(firmware::Side side, std::int16_t duty_q15) noexcept {
  const bool reverse = duty_q15 < 0;
  const std::uint32_t mag = reverse
                                ? static_cast<std::uint32_t>(-static_cast<std::int32_t>(duty_q15))
                                : static_cast<std::uint32_t>(duty_q15);
  const std::uint32_t ccr = mag * period_ / 32768u;
  const std::uint32_t s = static_cast<std::uint32_t>(side);
  reg(addr::kGpioC + gpio::kBsrr) = reverse ? (1u << s) : (1u << (s + 16));
  reg(addr::kTim3 + tim::kCcr1 + 4 * s) = ccr;
}

std::uint16_t Drive::count(firmware::Side side) const noexcept {
  const std::uint32_t t = side == firmware::Side::kLeft ? addr::kTim4 : addr::kTim8;
  return static_cast<std::uint16_t>(reg(t + tim::kCnt));
}

void EstopInput::init() noexcept {
  reg(rcc::kAhb1enr) |= 1u << 2;
  configure_pin(kEstopPin.port, kEstopPin.pin, Mode::kInput, 0, Pull::kUp);
}

bool EstopInput::active() const noexcept {
  return ((reg(kEstopPin.port + gpio::kIdr) >> kEstopPin.pin) & 1u) != 0;
}

void Watchdog::start_250ms() noexcept {
  reg(iwdg::kKr) = 0x5555;  // unlock PR/RLR
  reg(iwdg::kPr) = 3;       // LSI 32 kHz / 32 = 1 kHz
  reg(iwdg::kRlr) = 250;
  reg(iwdg::kKr) = 0xAAAA;
  reg(iwdg::kKr) = 0xCCCC;  // start; cannot be stopped until reset
}

void Watchdog::kick() noexcept {
  reg(iwdg::kKr) = 0xAAAA;
}

// ---- bxCAN1 ----

void BxCan::init(const Clocks& c) noexcept {
  reg(rcc::kApb1enr) |= 1u << 25;
  reg(rcc::kAhb1enr) |= 1u << 0;
  configure_pin(addr::kGpioA, 11, Mode::kAlternate, 9, Pull::kUp);
  configure_pin(addr::kGpioA, 12, Mode::kAlternate, 9);
  const std::uint32_t b = addr::kCan1;
  reg(b + can::kMcr) = can::kMcrInrq | can::kMcrAbom;  // init mode, automatic bus-off recovery
  std::uint32_t n = 0;
  while ((reg(b + can::kMsr) & can::kMsrInak) == 0 && ++n < 100'000) {
  }
  // 14 time quanta per bit: sync 1 + BS1 11 + BS2 2, sample point 86%; SJW 1.
  const std::uint32_t brp = c.pclk1_hz / (kCanBitrate * 14);
  reg(b + can::kBtr) = (1u << 20) | (10u << 16) | (brp - 1);
  // Filter bank 0: 32-bit mask mode, mask 0 (accept all), FIFO0.
  reg(b + can::kFmr) |= 1u;
  reg(b + can::kFm1r) &= ~1u;
  reg(b + can::kFs1r) |= 1u;
  reg(b + can::kFfa1r) &= ~1u;
  reg(b + can::kF0r1) = 0;
  reg(b + can::kF0r2) = 0;
  reg(b + can::kFa1r) |= 1u;
  reg(b + can::kFmr) &= ~1u;
  reg(b + can::kMcr) = can::kMcrAbom;  // leave init: joins the bus after 11 recessive bits
  n = 0;
  while ((reg(b + can::kMsr) & can::kMsrInak) != 0 && ++n < 100'000) {
  }
  running_ = (reg(b + can::kMsr) & can::kMsrInak) == 0;
}

bool BxCan::send(const proto::CanPayloadFrame& f) noexcept {
  const std::uint32_t b = addr::kCan1;
  const std::uint32_t tsr = reg(b + can::kTsr);
  for (std::uint32_t mb = 0; mb < 3; ++mb) {
    if ((tsr & (can::kTsrTme0 << mb)) == 0) continue;
    const std::uint32_t o = 0x10 * mb;
    reg(b + can::kTdt0r + o) = f.dlc;
    reg(b + can::kTdl0r + o) = f.data[0] | (f.data[1] << 8) | (f.data[2] << 16) |
                               (static_cast<std::uint32_t>(f.data[3]) << 24);
    reg(b + can::kTdh0r + o) = f.data[4] | (f.data[5] << 8) | (f.data[6] << 16) |
                               (static_cast<std::uint32_t>(f.data[7]) << 24);
    reg(b + can::kTi0r + o) = (static_cast<std::uint32_t>(f.id) << 21) | can::kTirTxrq;
    return true;
  }
  return false;
}

bool BxCan::receive(proto::CanPayloadFrame& f) noexcept {
  const std::uint32_t b = addr::kCan1;
  if ((reg(b + can::kRf0r) & 3u) == 0) return false;
  const std::uint32_t ri = reg(b + can::kRi0r);
  f.id = static_cast<std::uint16_t>(ri >> 21);
  f.dlc = static_cast<std::uint8_t>(reg(b + can::kRdt0r) & 0xFu);
  const std::uint32_t lo = reg(b + can::kRdl0r);
  const std::uint32_t hi = reg(b + can::kRdh0r);
  for (std::size_t k = 0; k < 4; ++k) {
    f.data[k] = static_cast<std::uint8_t>(lo >> (8 * k));
    f.data[k + 4] = static_cast<std::uint8_t>(hi >> (8 * k));
  }
  reg(b + can::kRf0r) = can::kRf0rRfom;
  // Extended or remote frames are not ours (the table uses 11-bit data frames).
  if (ri & ((1u << 2) | (1u << 1))) f.dlc = 0xFF;
  return true;
}

// ---- UART with CAN mirror ----

std::size_t UartCanLink::write(std::span<const std::uint8_t> bytes) noexcept {
  const std::size_t n = uart_.write(bytes);
  // Mailboxes full: the CAN copy is dropped (counted by the bridge), serial is unaffected.
  if (can_.running()) (void)bridge_.node_wrote(bytes.first(n), can_);
  return n;
}

std::size_t UartCanLink::read(std::span<std::uint8_t> buf) noexcept {
  // A CAN-borne frame is read whole before serial bytes, and starts only when the UART has
  // nothing: it then joins the serial stream between bursts. (A serial frame arriving in
  // two bursts around it breaks and is counted; a host uses one bus at a time.)
  if (bridge_.mid_frame()) return bridge_.read_into(buf, can_);
  const std::size_t n = uart_.read(buf);
  if (n != 0 || !can_.running()) return n;
  return bridge_.read_into(buf, can_);
}

}  // namespace ge::board
