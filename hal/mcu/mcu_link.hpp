#pragma once
// McuLink: the host's driver for the groundeye MCU node (firmware/), over any
// hal::SerialPort (COBS frames, proto/frame.hpp) or any hal::CanBus (the CAN mapping,
// proto/can_mapping.hpp), on the shared codec. One link gives three HAL faces:
// ranges() (RangeSensorArray), imu() (Imu) and motors() (MotorController).
//
// Non-blocking after connect(): every face's call first services the link (reads what has
// arrived, sends the heartbeat when due), and the owner should also call service() from its
// loop at least every heartbeat period, since the MCU stops the robot when heartbeats stop
// (100 ms). Not thread-safe: use it from one thread. No heap after construction.

#include <array>
#include <cstdint>
#include <optional>
#include <span>

#include "hal/can_bus.hpp"
#include "hal/imu.hpp"
#include "hal/motor_controller.hpp"
#include "hal/range_sensor.hpp"
#include "hal/serial_port.hpp"
#include "host/core/clock.hpp"
#include "host/core/result.hpp"
#include "proto/can_mapping.hpp"
#include "proto/frame.hpp"

namespace ge::hal::mcu {

struct McuLinkConfig {
  core::Nanos heartbeat_period_ns = 20 * core::kNanosPerMilli;  // 5 per MCU time-out
  core::Nanos stale_after_ns = 250 * core::kNanosPerMilli;  // no frame for this long: kDisconnected
  std::int32_t max_speed_mm_s = 1000;  // refused here already, before the MCU refuses it
};

class McuLink {
 public:
  McuLink(SerialPort& port, const core::Clock& clock, McuLinkConfig config = {}) noexcept;
  // The same node over CAN: the MCU's board mirrors its link onto bxCAN.
  McuLink(CanBus& bus, const core::Clock& clock, McuLinkConfig config = {}) noexcept;
  McuLink(const McuLink&) = delete;
  McuLink& operator=(const McuLink&) = delete;

  // Sends Hello (again every 100 ms) and services the link until the MCU has agreed, or
  // timeout_ns passes (kTimeout), or it answers with a version range that excludes ours
  // (kNotSupported). Agreed means: the MCU's Hello with a range that includes ours, then
  // its Status counting at least one frame received. A Hello alone is not proof, since
  // the MCU also sends one when it boots, before it has read anything of ours.
  // Blocks up to timeout_ns: start-up path.
  [[nodiscard]] core::Status connect(core::Nanos timeout_ns) noexcept;
  // The non-blocking half of connect(): sends Hello; service() then completes the
  // handshake (connected() turns true). For lockstep simulation, where time only moves
  // between calls.
  [[nodiscard]] core::Status begin_connect() noexcept;
  // Reads all available input and sends a heartbeat when due. Real-time path.
  void service() noexcept;

  [[nodiscard]] RangeSensorArray& ranges() noexcept { return ranges_; }
  [[nodiscard]] Imu& imu() noexcept { return imu_; }
  [[nodiscard]] MotorController& motors() noexcept { return motors_; }

  [[nodiscard]] bool connected() const noexcept { return agreed_; }
  // Receive statistics: serial framing errors, or on CAN the messages reassembled.
  [[nodiscard]] const proto::LinkStats& stats() const noexcept { return decoder_.stats(); }
  [[nodiscard]] const proto::CanStats& can_stats() const noexcept { return can_rx_.stats(); }
  // The MCU's last Status (its own link statistics, failsafe state, reset cause).
  [[nodiscard]] const std::optional<proto::Status>& mcu_status() const noexcept { return status_; }
  // The MCU's last MotorState as sent (its own time stamp, applied command seq, duties).
  [[nodiscard]] const std::optional<proto::MotorState>& mcu_motor_state() const noexcept {
    return motor_msg_;
  }
  [[nodiscard]] std::uint16_t last_command_seq() const noexcept { return cmd_seq_; }
  [[nodiscard]] std::uint32_t mcu_restarts() const noexcept { return mcu_restarts_; }

 private:
  class Ranges final : public RangeSensorArray {
   public:
    explicit Ranges(McuLink& l) noexcept : l_(l) {}
    [[nodiscard]] std::size_t count() const noexcept override { return l_.ranger_count_; }
    [[nodiscard]] core::Status read(std::span<RangeReading> out) noexcept override;

   private:
    McuLink& l_;
  };
  class ImuFace final : public Imu {
   public:
    explicit ImuFace(McuLink& l) noexcept : l_(l) {}
    [[nodiscard]] core::Result<ImuSample> read() noexcept override;

   private:
    McuLink& l_;
  };
  class Motors final : public MotorController {
   public:
    explicit Motors(McuLink& l) noexcept : l_(l) {}
    [[nodiscard]] core::Status enable() override;
    [[nodiscard]] core::Status disable() noexcept override;
    [[nodiscard]] core::Status set_velocity(const MotorCommand& cmd) noexcept override;
    [[nodiscard]] core::Status estop() noexcept override;
    [[nodiscard]] core::Status clear_faults() override;
    [[nodiscard]] core::Result<MotorState> state() noexcept override;

   private:
    McuLink& l_;
  };

  template <typename M>
  [[nodiscard]] core::Status send(const M& m) noexcept;
  [[nodiscard]] core::Status send_command(std::int16_t left, std::int16_t right,
                                          std::uint8_t flags) noexcept;
  void on_frame(const proto::Frame& f, core::Nanos now) noexcept;
  void on_status(const proto::Status& m, core::Nanos now) noexcept;
  // Reads what the transport has (waiting up to timeout_ns for the first data) and hands
  // every whole message to on_frame. False on a transport error other than kWouldBlock.
  [[nodiscard]] core::Status receive(core::Nanos timeout_ns) noexcept;
  [[nodiscard]] core::Status send_hello() noexcept;
  [[nodiscard]] core::Status check_live() const noexcept;

  SerialPort* port_ = nullptr;  // exactly one of port_ and can_ is set
  CanBus* can_ = nullptr;
  const core::Clock& clock_;
  McuLinkConfig config_;
  proto::FrameDecoder decoder_{};
  proto::CanReassembler can_rx_{};
  Ranges ranges_{*this};
  ImuFace imu_{*this};
  Motors motors_{*this};

  bool agreed_ = false;
  bool refused_ = false;
  bool hello_ok_ = false;  // the MCU's Hello arrived with a version range including ours
  std::uint8_t ranger_count_ = 0;
  std::uint8_t tx_seq_ = 0;
  std::uint16_t cmd_seq_ = 0;
  std::uint32_t hb_seq_ = 0;
  core::Nanos next_heartbeat_ns_ = 0;
  core::Nanos last_rx_ns_ = 0;
  bool enabled_ = false;
  std::uint32_t mcu_restarts_ = 0;

  std::optional<proto::RangeReport> ranges_msg_;
  core::Nanos ranges_rx_ns_ = 0;
  std::optional<proto::ImuReport> imu_msg_;
  core::Nanos imu_rx_ns_ = 0;
  std::optional<proto::MotorState> motor_msg_;
  core::Nanos motor_rx_ns_ = 0;
  std::optional<proto::Status> status_;
};

}  // namespace ge::hal::mcu
