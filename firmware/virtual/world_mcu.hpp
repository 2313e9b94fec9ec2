#pragma once
// WorldMcu: the virtual MCU driven by the simulated world, in lockstep. The unchanged
// firmware/core Node runs on peripherals that read and move hal/sim's SimWorld, and the
// host's real driver (hal/mcu McuLink, with the real proto/ codec and COBS framing) talks to
// it through an in-process byte pipe. Same motor commands, failsafe and range reports as on
// the robot; no real time anywhere (ArduPilot SITL habit: a simulated device behind the
// real parser, STYLE.md).
//
// Every 1 ms physics substep of SimWorld (SubstepObserver) the bench:
//  1. sets the Node's microsecond clock to the world's time (SimWorld::clock(), counted from
//     the bench's construction); the host's McuLink runs on that same clock;
//  2. moves the bytes the host wrote into the Node's receive ring, polls the Node once
//     (its 1 kHz tick: PI loops, failsafe, ranger schedule, IMU sampling, reports);
//  3. turns the Node's PWM into track commands, command_tracks(duty * full_duty_speed):
//     the track speed a DC motor reaches at that duty without load, which SimWorld then
//     approaches within the robot's acceleration limits (and stalls against obstacles);
//  4. moves the Node's bytes to the host and, unless host_services is off, calls
//     McuLink::service() (the host's driver servicing its port every 1 ms: heartbeats).
// Sensors: a trigger pulse fires an HC-SR04 echo timed from the world's noise-free range
// along the ranger's cone at that instant (SimRangeSensorArray::true_range_mm, the sim's
// sonar geometry; nothing within 2 * max_mm: the 38 ms no-echo pulse); the MPU-6050
// register file carries the world's attitude (flat floor: roll = pitch = 0), yaw rate and
// body acceleration (forward, centripetal); the encoders count the world's measured track
// travel (SimWorld::BaseState::encoder_counts, counts_per_m of the world, x4 counts) modulo
// 2^16, as a hardware counter does.
//
// Not modelled: the serial line's baud rate (bytes arrive in the next substep), sensor
// noise (the world's sonar/IMU noise models apply to hal/sim's own drivers only).
// Start-up allocates; after_substep() does not. Not thread-safe (SimWorld's thread).

#include <cstdint>
#include <memory>
#include <vector>

#include "firmware/core/node.hpp"
#include "firmware/virtual/sim_peripherals.hpp"
#include "hal/mcu/mcu_link.hpp"
#include "hal/mock/mock_serial_port.hpp"
#include "hal/sim/sim_range_sensor_array.hpp"
#include "hal/sim/sim_world.hpp"

namespace ge::firmware::sim {

struct WorldMcuConfig {
  // Where the rangers sit and look (robot frame); 1 to kMaxRangers of them, or none (the
  // node then keeps one channel that never sees an echo).
  std::vector<hal::sim::RangerModel> rangers;
  // Track speed at full duty without load: the speed loop's default gains are designed for
  // 1500 mm/s at full duty (firmware/core/speed_loop.hpp).
  double full_duty_speed_mm_s = 1500.0;
  // The host's driver is serviced every substep (off: only when the owner calls the faces
  // or service(), so heartbeats stop when the owner stops).
  bool host_services = true;
  hal::mcu::McuLinkConfig link{};
};

class WorldMcu final : public hal::sim::SubstepObserver {
 public:
  // Builds the node and the link, attaches to world (which must outlive this and have no
  // other observer) and completes the version handshake (no time passes). Start-up: throws
  // std::invalid_argument naming the problem (too many rangers, observer taken) and
  // std::runtime_error when the handshake fails.
  WorldMcu(hal::sim::SimWorld& world, WorldMcuConfig config);
  ~WorldMcu() override;
  WorldMcu(const WorldMcu&) = delete;
  WorldMcu& operator=(const WorldMcu&) = delete;

  void after_substep(hal::sim::SimWorld& world) noexcept override;

  // The host's side: the three HAL faces and the driver itself.
  [[nodiscard]] hal::mcu::McuLink& link() noexcept { return link_; }

  // The MCU's side, for tests and tools.
  [[nodiscard]] const Node& node() const noexcept { return node_; }
  [[nodiscard]] std::int16_t duty_q15(Side side) const noexcept { return drive_.duty(side); }
  void set_estop_input(bool active) noexcept { estop_.set(active); }
  void set_host_services(bool on) noexcept { config_.host_services = on; }
  [[nodiscard]] std::uint32_t node_time_us() const noexcept { return mcu_clock_.now_us(); }
  // The world's range (mm; 0 = nothing in range) that ranger ch was triggered on at node
  // time trigger_us (a RangeReading's stamp), among its last 8 triggers; -1 if not found.
  [[nodiscard]] std::int64_t true_range_at_trigger_mm(std::uint8_t ch,
                                                      std::uint32_t trigger_us) const noexcept {
    return rangers_.range_at(ch, trigger_us);
  }

 private:
  // The rangers: each trigger samples the world's true range along that ranger's cone.
  class WorldRangers final : public RangerTrigger, public EchoCapture {
   public:
    WorldRangers(const MicrosClock& clock, const hal::sim::SimWorld& world,
                 std::vector<hal::sim::RangerModel> models);
    void pulse(std::uint8_t ch) noexcept override;
    [[nodiscard]] bool pop_edge(std::uint8_t ch, CaptureEdge& out) noexcept override {
      return echoes_.pop_edge(ch, out);
    }
    [[nodiscard]] std::int64_t range_at(std::uint8_t ch, std::uint32_t trigger_us) const noexcept;

   private:
    struct Shot {
      std::uint32_t trigger_us = 0;
      std::uint32_t range_mm = 0;
      bool used = false;
    };
    const MicrosClock& clock_;
    SimRangers echoes_;
    hal::sim::SimRangeSensorArray geometry_;  // only its true_range_mm()
    std::array<std::array<Shot, 8>, kMaxRangers> shots_{};
    std::array<std::size_t, kMaxRangers> next_shot_{};
  };
  class WorldDrive final : public MotorPwm, public QuadratureEncoder {
   public:
    explicit WorldDrive(const hal::sim::SimWorld& world) noexcept : world_(world) {}
    void set_duty(Side side, std::int16_t duty_q15) noexcept override {
      duty_[static_cast<std::size_t>(side)] = duty_q15;
    }
    [[nodiscard]] std::uint16_t count(Side side) const noexcept override;
    [[nodiscard]] std::int16_t duty(Side side) const noexcept {
      return duty_[static_cast<std::size_t>(side)];
    }

   private:
    const hal::sim::SimWorld& world_;
    std::array<std::int16_t, 2> duty_{};
  };

  void sync_clock() noexcept;
  void pump_to_node() noexcept;
  void pump_to_host() noexcept;
  void set_imu() noexcept;

  hal::sim::SimWorld& world_;
  const core::Clock& clock_;
  WorldMcuConfig config_;
  core::Nanos t0_ns_;
  SimClock mcu_clock_;
  SimByteLink mcu_link_;
  WorldRangers rangers_;
  SimMpu6050 imu_;
  WorldDrive drive_;
  SimInput estop_;
  Node node_;
  hal::mock::MockSerialPort port_;
  hal::mcu::McuLink link_;
  std::array<std::uint8_t, 512> buf_{};
};

}  // namespace ge::firmware::sim
