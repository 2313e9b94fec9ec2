#pragma once
// Models of the node's peripherals, for the host tests and the virtual MCU: the world is
// simulated behind the same interfaces the STM32F405 board implements, so firmware/core
// runs unchanged (ArduPilot SITL habit: a simulated device behind the real interface).
// Fixed-size storage only; the clock is stepped by the owner.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware/core/mpu6050.hpp"
#include "firmware/core/peripherals.hpp"
#include "firmware/core/ranger_scheduler.hpp"

namespace ge::firmware::sim {

class SimClock final : public MicrosClock {
 public:
  [[nodiscard]] std::uint32_t now_us() const noexcept override { return now_us_; }
  void advance_us(std::uint32_t dt) noexcept { now_us_ += dt; }
  void set_us(std::uint32_t t) noexcept { now_us_ = t; }

 private:
  std::uint32_t now_us_ = 0;
};

// HC-SR04 models: a trigger schedules a rise 450 us later and a fall after the round trip
// to the configured distance (or 38 ms with nothing in range); edges become visible to
// pop_edge() once the clock has passed their stamp, as a timer capture would deliver them.
class SimRangers final : public RangerTrigger, public EchoCapture {
 public:
  static constexpr std::uint32_t kRiseDelayUs = 450;
  static constexpr std::uint32_t kNoEchoWidthUs = 38'000;

  explicit SimRangers(const MicrosClock& clock) noexcept : clock_(clock) {}

  // distance_mm 0: nothing in range (38 ms echo). dead: never raises echo.
  void set_distance_mm(std::uint8_t ch, std::uint32_t distance_mm) noexcept {
    distance_mm_[ch] = distance_mm;
  }
  void set_dead(std::uint8_t ch, bool dead) noexcept { dead_[ch] = dead; }

  void pulse(std::uint8_t ch) noexcept override;
  [[nodiscard]] bool pop_edge(std::uint8_t ch, CaptureEdge& out) noexcept override;

  [[nodiscard]] std::size_t trigger_count(std::uint8_t ch) const noexcept { return triggers_[ch]; }
  [[nodiscard]] std::uint32_t last_trigger_us(std::uint8_t ch) const noexcept {
    return last_trigger_us_[ch];
  }

 private:
  struct Pending {
    std::array<CaptureEdge, 4> edges{};
    std::size_t head = 0;
    std::size_t size = 0;
  };
  const MicrosClock& clock_;
  std::array<std::uint32_t, kMaxRangers> distance_mm_{};
  std::array<bool, kMaxRangers> dead_{};
  std::array<Pending, kMaxRangers> pending_{};
  std::array<std::size_t, kMaxRangers> triggers_{};
  std::array<std::uint32_t, kMaxRangers> last_trigger_us_{};
};

// MPU-6050 register file behind an I2cBus: answers WHO_AM_I, records the configuration
// writes, and serves the burst registers (big-endian) from a body attitude and rates.
class SimMpu6050 final : public I2cBus {
 public:
  [[nodiscard]] bool write(std::uint8_t address,
                           std::span<const std::uint8_t> bytes) noexcept override;
  [[nodiscard]] bool write_read(std::uint8_t address, std::span<const std::uint8_t> tx,
                                std::span<std::uint8_t> rx) noexcept override;

  // The true attitude and rates the sensor sees (gravity 1 g); noise added by the owner.
  // ax, ay: the body's own acceleration (mm/s^2, x forward, y left), which the
  // accelerometer adds to gravity's specific force.
  void set_state(double roll_rad, double pitch_rad, double gx_rad_s, double gy_rad_s,
                 double gz_rad_s, double ax_mm_s2 = 0.0, double ay_mm_s2 = 0.0) noexcept;
  void set_raw_accel(std::int16_t x, std::int16_t y, std::int16_t z) noexcept;
  void set_present(bool p) noexcept { present_ = p; }
  void fail_next_reads(int n) noexcept { fail_reads_ = n; }

  [[nodiscard]] std::uint8_t reg(std::uint8_t r) const noexcept { return regs_[r]; }
  [[nodiscard]] bool asleep() const noexcept { return (regs_[mpu6050::kRegPwrMgmt1] & 0x40u) != 0; }

 private:
  void put_be(std::uint8_t reg, std::int16_t v) noexcept;
  std::array<std::uint8_t, 128> regs_ = [] {
    std::array<std::uint8_t, 128> r{};
    r[mpu6050::kRegPwrMgmt1] = 0x40;  // power-on: SLEEP set
    r[mpu6050::kRegWhoAmI] = mpu6050::kWhoAmIValue;
    return r;
  }();
  bool present_ = true;
  int fail_reads_ = 0;
};

// Two DC motors with gearbox and encoder: first-order speed response to duty,
// v' = (v_max * duty - v) / tau, integrated at the step the owner calls.
class SimDrive final : public MotorPwm, public QuadratureEncoder {
 public:
  struct Params {
    double v_max_mm_s = 1500.0;  // at full duty
    double tau_s = 0.08;
    double mm_per_count = 10138.0 / 65536.0;
  };
  SimDrive() noexcept : SimDrive(Params{}) {}
  explicit SimDrive(const Params& p) noexcept : p_(p) {}

  void set_duty(Side side, std::int16_t duty_q15) noexcept override;
  [[nodiscard]] std::uint16_t count(Side side) const noexcept override;

  void step(double dt_s) noexcept;
  void set_blocked(Side side, bool blocked) noexcept { blocked_[idx(side)] = blocked; }
  [[nodiscard]] double speed_mm_s(Side side) const noexcept { return speed_[idx(side)]; }
  [[nodiscard]] std::int16_t duty_q15(Side side) const noexcept { return duty_[idx(side)]; }

 private:
  static constexpr std::size_t idx(Side s) noexcept { return static_cast<std::size_t>(s); }
  Params p_;
  std::array<std::int16_t, 2> duty_{};
  std::array<double, 2> speed_{};
  std::array<double, 2> position_counts_{};
  std::array<bool, 2> blocked_{};
};

class SimInput final : public DigitalInput {
 public:
  [[nodiscard]] bool active() const noexcept override { return active_; }
  void set(bool a) noexcept { active_ = a; }

 private:
  bool active_ = false;
};

// A byte pipe for the node's link: the test (or the pty pump) pushes host bytes in and
// takes the node's bytes out. tx_capacity bounds what the node may queue, like a UART ring.
class SimByteLink final : public ByteLink {
 public:
  static constexpr std::size_t kCapacity = 4096;

  [[nodiscard]] std::size_t read(std::span<std::uint8_t> buf) noexcept override;
  [[nodiscard]] std::size_t tx_space() const noexcept override { return tx_limit_ - tx_size_; }
  std::size_t write(std::span<const std::uint8_t> bytes) noexcept override;
  [[nodiscard]] std::uint32_t take_overruns() noexcept override {
    const std::uint32_t o = overruns_;
    overruns_ = 0;
    return o;
  }

  // Host side. push_rx: false (nothing queued) when it does not fit.
  bool push_rx(std::span<const std::uint8_t> bytes) noexcept;
  std::size_t take_tx(std::span<std::uint8_t> out) noexcept;
  void set_tx_limit(std::size_t limit) noexcept {
    tx_limit_ = limit < kCapacity ? limit : kCapacity;
  }
  void add_overruns(std::uint32_t n) noexcept { overruns_ += n; }

 private:
  std::array<std::uint8_t, kCapacity> rx_{};
  std::size_t rx_head_ = 0;
  std::size_t rx_size_ = 0;
  std::array<std::uint8_t, kCapacity> tx_{};
  std::size_t tx_size_ = 0;
  std::size_t tx_limit_ = kCapacity;
  std::uint32_t overruns_ = 0;
};

}  // namespace ge::firmware::sim
