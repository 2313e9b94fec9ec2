#pragma once
// The peripherals firmware/core drives, as interfaces. A board (firmware/board/<mcu>/)
// implements them on registers; tests and the virtual MCU implement them on models. Nothing
// here names a register, a pin or an OS call (modm/Zephyr habit: logic over interfaces,
// wiring is the board's data).

#include <cstddef>
#include <cstdint>
#include <span>

namespace ge::firmware {

enum class Side : std::uint8_t { kLeft = 0, kRight = 1 };

// Free-running microsecond time. Wraps every 2^32 us (71.6 min): compare with differences
// (elapsed_us()), never with <.
class MicrosClock {
 public:
  virtual ~MicrosClock() = default;
  [[nodiscard]] virtual std::uint32_t now_us() const noexcept = 0;
};

[[nodiscard]] constexpr std::int32_t elapsed_us(std::uint32_t now_us,
                                                std::uint32_t then_us) noexcept {
  return static_cast<std::int32_t>(now_us - then_us);
}

// One edge of an echo line, stamped by a timer's input capture (not by software, so the
// main loop's latency does not enter the range).
struct CaptureEdge {
  std::uint32_t stamp_us = 0;
  bool rising = false;
};

class EchoCapture {
 public:
  virtual ~EchoCapture() = default;
  // Oldest unread edge of channel; false when there is none.
  [[nodiscard]] virtual bool pop_edge(std::uint8_t channel, CaptureEdge& out) noexcept = 0;
};

class RangerTrigger {
 public:
  virtual ~RangerTrigger() = default;
  // Starts a >= 10 us high pulse on the channel's trigger line (HC-SR04 datasheet).
  virtual void pulse(std::uint8_t channel) noexcept = 0;
};

class I2cBus {
 public:
  virtual ~I2cBus() = default;
  // 7-bit address. False on NACK, bus error or time-out.
  [[nodiscard]] virtual bool write(std::uint8_t address,
                                   std::span<const std::uint8_t> bytes) noexcept = 0;
  // Write tx, repeated start, read rx.size() bytes.
  [[nodiscard]] virtual bool write_read(std::uint8_t address, std::span<const std::uint8_t> tx,
                                        std::span<std::uint8_t> rx) noexcept = 0;
};

class MotorPwm {
 public:
  virtual ~MotorPwm() = default;
  // Signed duty, Q15 (-32767..32767 = full reverse..full forward); 0 brakes to coast.
  virtual void set_duty(Side side, std::int16_t duty_q15) noexcept = 0;
};

class QuadratureEncoder {
 public:
  virtual ~QuadratureEncoder() = default;
  // The hardware counter (x4 decoding), free-running modulo 2^16; the core accumulates
  // differences, so it must be read at least every 2^15 counts.
  [[nodiscard]] virtual std::uint16_t count(Side side) const noexcept = 0;
};

class DigitalInput {
 public:
  virtual ~DigitalInput() = default;
  [[nodiscard]] virtual bool active() const noexcept = 0;  // polarity is the board's business
};

// The host link's byte stream (UART, USB CDC, a pty in the virtual MCU). Non-blocking.
class ByteLink {
 public:
  virtual ~ByteLink() = default;
  // Up to buf.size() received bytes; 0 when none.
  [[nodiscard]] virtual std::size_t read(std::span<std::uint8_t> buf) noexcept = 0;
  // Free transmit space: the node writes only whole frames that fit.
  [[nodiscard]] virtual std::size_t tx_space() const noexcept = 0;
  // Queues bytes (bytes.size() <= tx_space()). Returns how many were queued.
  virtual std::size_t write(std::span<const std::uint8_t> bytes) noexcept = 0;
  // Receive bytes lost in hardware since the last call (UART overrun).
  [[nodiscard]] virtual std::uint32_t take_overruns() noexcept { return 0; }
};

}  // namespace ge::firmware
