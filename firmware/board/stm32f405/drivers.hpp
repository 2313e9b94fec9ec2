#pragma once
// STM32F405 implementations of firmware/core's peripheral interfaces, on registers
// (RM0090). One object per peripheral; the ISRs in drivers.cpp fill the rings.

#include <array>
#include <atomic>
#include <cstdint>

#include "firmware/core/can_link.hpp"
#include "firmware/core/peripherals.hpp"
#include "proto/can_mapping.hpp"
#include "proto/enums.hpp"

namespace ge::board {

struct Clocks {
  std::uint32_t sysclk_hz = 16'000'000;
  std::uint32_t pclk1_hz = 16'000'000;
  std::uint32_t pclk2_hz = 16'000'000;
  std::uint32_t tim_apb1_hz = 16'000'000;  // x2 when the APB1 prescaler is not 1
  std::uint32_t tim_apb2_hz = 16'000'000;
  bool hse_pll = false;     // false: HSE or PLL did not start; running on HSI 16 MHz
  bool rcc_present = true;  // false: RCC reads as zero, i.e. an emulator without an RCC model
};

// HSE 8 MHz -> PLL 168 MHz, AHB 168, APB1 42, APB2 84 (RM0090 6.3.2). Every wait has a
// bound; when the crystal or PLL does not come up the board stays on HSI and says so.
[[nodiscard]] Clocks init_clock_tree() noexcept;
[[nodiscard]] proto::ResetCause read_and_clear_reset_cause() noexcept;

// Single-producer single-consumer byte ring between an ISR and the main loop.
template <std::size_t N>
class IsrRing {
  static_assert((N & (N - 1)) == 0, "power of two");

 public:
  bool push(std::uint8_t b) noexcept {
    const std::uint32_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) == N) return false;
    buf_[h & (N - 1)] = b;
    head_.store(h + 1, std::memory_order_release);
    return true;
  }
  bool pop(std::uint8_t& b) noexcept {
    const std::uint32_t t = tail_.load(std::memory_order_relaxed);
    if (head_.load(std::memory_order_acquire) == t) return false;
    b = buf_[t & (N - 1)];
    tail_.store(t + 1, std::memory_order_release);
    return true;
  }
  [[nodiscard]] std::size_t free() const noexcept {
    return N - (head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire));
  }

 private:
  std::array<std::uint8_t, N> buf_{};
  std::atomic<std::uint32_t> head_{0};
  std::atomic<std::uint32_t> tail_{0};
};

// TIM2, 32-bit, 1 MHz: the microsecond clock, and both-edge input capture of the four
// echo lines on CH1..CH4, so echo timing does not depend on main-loop latency.
class Tim2MicrosAndCapture final : public firmware::MicrosClock, public firmware::EchoCapture {
 public:
  void init(const Clocks& c) noexcept;
  [[nodiscard]] std::uint32_t now_us() const noexcept override;
  [[nodiscard]] bool pop_edge(std::uint8_t channel, firmware::CaptureEdge& out) noexcept override;
  void on_irq() noexcept;
  void busy_wait_us(std::uint32_t us) const noexcept;

 private:
  struct EdgeRing {
    std::array<firmware::CaptureEdge, 8> edges{};
    std::atomic<std::uint32_t> head{0};
    std::atomic<std::uint32_t> tail{0};
  };
  std::array<EdgeRing, 4> rings_{};
};

class RangerTriggers final : public firmware::RangerTrigger {
 public:
  explicit RangerTriggers(const Tim2MicrosAndCapture& clock) noexcept : clock_(clock) {}
  void init() noexcept;
  void pulse(std::uint8_t channel) noexcept override;

 private:
  const Tim2MicrosAndCapture& clock_;
};

class UartLink final : public firmware::ByteLink {
 public:
  void init(const Clocks& c, std::uint32_t baud) noexcept;
  [[nodiscard]] std::size_t read(std::span<std::uint8_t> buf) noexcept override;
  [[nodiscard]] std::size_t tx_space() const noexcept override { return tx_.free(); }
  std::size_t write(std::span<const std::uint8_t> bytes) noexcept override;
  [[nodiscard]] std::uint32_t take_overruns() noexcept override {
    return overruns_.exchange(0, std::memory_order_relaxed);
  }
  void on_irq() noexcept;

 private:
  IsrRing<256> rx_;
  IsrRing<1024> tx_;
  std::atomic<std::uint32_t> overruns_{0};
};

// I2C1 master, polled, every wait bounded by time (a stuck bus fails the call, and the
// next call resets the peripheral).
class I2c1 final : public firmware::I2cBus {
 public:
  explicit I2c1(const Tim2MicrosAndCapture& clock) noexcept : clock_(clock) {}
  void init(const Clocks& c) noexcept;
  [[nodiscard]] bool write(std::uint8_t address,
                           std::span<const std::uint8_t> bytes) noexcept override;
  [[nodiscard]] bool write_read(std::uint8_t address, std::span<const std::uint8_t> tx,
                                std::span<std::uint8_t> rx) noexcept override;

 private:
  [[nodiscard]] bool wait_sr1(std::uint32_t mask) noexcept;
  [[nodiscard]] bool start_and_address(std::uint8_t address_rw) noexcept;
  void fail() noexcept;
  const Tim2MicrosAndCapture& clock_;
  Clocks clocks_{};
  bool needs_reset_ = false;
};

// TIM3 CH1/CH2 PWM + direction pins; TIM4 and TIM8 in encoder mode.
class Drive final : public firmware::MotorPwm, public firmware::QuadratureEncoder {
 public:
  void init(const Clocks& c) noexcept;
  void set_duty(firmware::Side side, std::int16_t duty_q15) noexcept override;
  [[nodiscard]] std::uint16_t count(firmware::Side side) const noexcept override;

 private:
  std::uint32_t period_ = 1;
};

class EstopInput final : public firmware::DigitalInput {
 public:
  void init() noexcept;
  [[nodiscard]] bool active() const noexcept override;
};

class Watchdog {
 public:
  void start_250ms() noexcept;
  void kick() noexcept;
};

// bxCAN1 at 500 kbit/s, accept-all filter into FIFO0, three transmit mailboxes.
class BxCan final : public firmware::CanFramePort {
 public:
  void init(const Clocks& c) noexcept;
  [[nodiscard]] bool send(const proto::CanPayloadFrame& f) noexcept override;
  [[nodiscard]] bool receive(proto::CanPayloadFrame& f) noexcept override;
  [[nodiscard]] bool running() const noexcept { return running_; }

 private:
  bool running_ = false;
};

// The host link over the UART with a CAN mirror: every frame the node sends also goes out
// on CAN (proto/can_mapping.hpp), and messages arriving on CAN are turned back into serial
// frames for the node, so a host on either bus talks to the same node logic.
class UartCanLink final : public firmware::ByteLink {
 public:
  UartCanLink(UartLink& uart, BxCan& can) noexcept : uart_(uart), can_(can) {}
  [[nodiscard]] std::size_t read(std::span<std::uint8_t> buf) noexcept override;
  [[nodiscard]] std::size_t tx_space() const noexcept override { return uart_.tx_space(); }
  std::size_t write(std::span<const std::uint8_t> bytes) noexcept override;
  [[nodiscard]] std::uint32_t take_overruns() noexcept override { return uart_.take_overruns(); }

 private:
  UartLink& uart_;
  BxCan& can_;
  firmware::CanMessageBridge bridge_{};
};

}  // namespace ge::board
