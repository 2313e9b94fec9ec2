#pragma once
// The sensor-and-motor node: rangers, IMU, speed loops and failsafe behind the host link.
// The board's main() (or the virtual MCU) builds the peripherals, a Node on them, calls
// start() once and poll() in its loop. Everything is time-driven from MicrosClock; no
// interrupts are needed by the logic (the board's ISRs only fill capture and UART rings).
//
// Rates: speed loop 1 kHz; IMU sampled at 100 Hz; MotorState at 50 Hz; RangeReport once per
// ranger cycle; Status at 2 Hz and on every hello; Hello at start-up and in answer to one.

#include <cstdint>

#include "firmware/core/complementary_filter.hpp"
#include "firmware/core/failsafe.hpp"
#include "firmware/core/link_endpoint.hpp"
#include "firmware/core/motor_control.hpp"
#include "firmware/core/mpu6050.hpp"
#include "firmware/core/node_config.hpp"
#include "firmware/core/peripherals.hpp"
#include "firmware/core/ranger_scheduler.hpp"
#include "proto/enums.hpp"

namespace ge::firmware {

struct NodePeripherals {
  MicrosClock& clock;
  ByteLink& link;
  RangerTrigger& trigger;
  EchoCapture& capture;
  I2cBus& i2c;
  MotorPwm& pwm;
  QuadratureEncoder& encoders;
  DigitalInput& estop;
};

// What the board knows about itself (data, from the board config).
struct BoardInfo {
  std::uint32_t build_id = 0;
  proto::ResetCause reset_cause = proto::ResetCause::kUnknown;
  std::uint8_t ranger_count = 4;
  DriveGeometry geometry{};
  Mpu6050Config imu{};
};

class Node {
 public:
  static constexpr std::uint32_t kTickUs = 1000;
  static constexpr std::uint32_t kImuPeriodUs = 10'000;
  static constexpr std::uint32_t kMotorStatePeriodUs = 20'000;
  static constexpr std::uint32_t kStatusPeriodUs = 500'000;

  Node(const NodePeripherals& p, const BoardInfo& board) noexcept;

  void start() noexcept;
  void poll() noexcept;

  [[nodiscard]] const proto::LinkStats& link_stats() const noexcept { return link_.stats(); }
  [[nodiscard]] proto::FailsafeState failsafe_state() const noexcept { return failsafe_.state(); }
  [[nodiscard]] const MotorControl& motors() const noexcept { return motors_; }
  [[nodiscard]] const NodeConfig& config() const noexcept { return config_; }
  [[nodiscard]] bool session_agreed() const noexcept { return agreed_; }
  [[nodiscard]] std::uint16_t faults() const noexcept { return faults_; }
  [[nodiscard]] AttitudeQ16 attitude() const noexcept { return filter_.attitude(); }

 private:
  void on_frame(const proto::Frame& f, std::uint32_t now_us) noexcept;
  void on_hello(const proto::Hello& m) noexcept;
  void on_heartbeat(const proto::Heartbeat& m, std::uint32_t now_us) noexcept;
  void on_motor_command(const proto::MotorCommand& m, std::uint32_t now_us) noexcept;
  void on_config(const proto::Config& m, std::uint32_t now_us) noexcept;
  void control_tick(std::uint32_t now_us) noexcept;
  void sample_imu(std::uint32_t now_us) noexcept;
  void send_hello() noexcept;
  void send_status(std::uint32_t now_us) noexcept;
  void send_motor_state(std::uint32_t now_us) noexcept;
  void send_ranges(std::uint32_t now_us) noexcept;

  NodePeripherals p_;
  BoardInfo board_;
  NodeConfig config_{};
  LinkEndpoint link_;
  RangerScheduler rangers_;
  Mpu6050 imu_;
  ComplementaryFilter filter_{};
  MotorControl motors_;
  Failsafe failsafe_{};

  bool agreed_ = false;
  bool have_cmd_seq_ = false;
  std::uint16_t last_cmd_seq_ = 0;
  bool have_hb_seq_ = false;
  std::uint32_t last_hb_seq_ = 0;
  std::int32_t target_left_mm_s_ = 0;
  std::int32_t target_right_mm_s_ = 0;
  std::uint16_t faults_ = 0;
  std::uint32_t start_us_ = 0;
  std::uint32_t next_tick_us_ = 0;
  std::uint32_t next_imu_us_ = 0;
  std::uint32_t next_motor_state_us_ = 0;
  std::uint32_t next_status_us_ = 0;
  std::uint32_t last_imu_us_ = 0;
  std::uint8_t imu_samples_ = 0;
  ImuSampleFixed imu_sample_{};
  bool imu_error_ = false;
};

}  // namespace ge::firmware
