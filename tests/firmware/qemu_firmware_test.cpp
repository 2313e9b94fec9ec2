// The real firmware image (firmware/board/stm32f405, built with arm-none-eabi-gcc) in
// qemu-system-arm -M netduinoplus2, its USART1 on a pseudo-terminal, driven by the host's
// McuLink over hal/linux's TermiosSerialPort: the host side a robot would run, against the
// bytes the MCU would send.
//
// Time: QEMU runs with -icount shift=1,sleep=off, so emulated time advances with the
// instructions the guest executes (2 ns each), not with the wall clock. A loaded machine
// slows the guest and its clock together, and a descheduled QEMU sees no time pass. This
// test's process is another matter: while it waits for a CPU, QEMU runs on, so the reports
// it reads can be old (the failsafe test bounds the time-out by the node's own stamps on
// both sides), and a stall of 100 ms of node time would trip the heartbeat time-out (the
// test runs RUN_SERIAL, so only QEMU shares the two cores with it). The test prints the
// emulated/wall ratio. Everything about time is judged in the node's own clock
// (MotorState.stamp_us, Status.uptime_ms); wall-clock deadlines are only generous bounds.
//
// Exit code 77 (CTest: skipped) when qemu-system-arm is not installed; a missing image is a
// failure, since CMake builds it whenever this test is registered.
#include <gtest/gtest.h>

#include <cstdio>
#include <ctime>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "hal/linux/termios_serial_port.hpp"
#include "hal/mcu/mcu_link.hpp"
#include "proto/enums.hpp"
#include "proto/frame.hpp"
#include "tests/firmware/qemu_machine.hpp"

namespace ge::hal::mcu {
namespace {

std::string g_qemu;  // set by main()

constexpr core::Nanos kSecond = core::kNanosPerSecond;
// Wall-clock bounds: far above what any step needs here (the test prints its times).
constexpr core::Nanos kBootDeadline = 30 * kSecond;
constexpr core::Nanos kStepDeadline = 60 * kSecond;

[[nodiscard]] std::uint32_t frame_errors(const proto::Status& s) {
  return std::uint32_t{s.crc_errors} + s.cobs_errors + s.oversized_frames + s.wrong_version +
         s.unknown_type + s.bad_length;
}

void nap_ms(int ms) {
  timespec t{0, static_cast<long>(ms) * 1'000'000L};
  nanosleep(&t, nullptr);
}

class QemuFirmwareTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    test::QemuOptions o;
    o.qemu = g_qemu;
    o.kernel = GE_FIRMWARE_ELF;
    o.log_path = std::string("qemu_") + info->name() + ".log";
    o.extra = {"-icount", "shift=1,sleep=off"};
    qemu_ = std::make_unique<test::QemuMachine>(o);
    const core::Nanos t0 = clock_.now_ns();
    ASSERT_TRUE(qemu_->start(kBootDeadline)) << qemu_->error();
    linux_hal::SerialConfig sc;
    sc.device = qemu_->pty();
    sc.baud = 230'400;  // the board's rate; a pty ignores it
    port_ = std::make_unique<linux_hal::TermiosSerialPort>(clock_, sc);
    ASSERT_TRUE(port_->open().ok()) << "cannot open " << sc.device;
    // The node's reports come at its rates in emulated time, a fraction of wall time: a
    // wall-clock staleness limit meant for silicon (250 ms) would call the link dead.
    McuLinkConfig lc;
    lc.stale_after_ns = 5 * kSecond;
    link_ = std::make_unique<McuLink>(*port_, clock_, lc);
    const auto s = link_->connect(kBootDeadline);
    ASSERT_TRUE(s.ok()) << s.error().message << "\n" << qemu_->log();
    std::printf("[qemu] %s: QEMU start to version agreed: %.0f ms wall\n", info->name(),
                static_cast<double>(clock_.now_ns() - t0) / 1e6);
  }

  void TearDown() override {
    if (HasFailure() && qemu_) std::printf("[qemu] log:\n%s\n", qemu_->log().c_str());
    link_.reset();
    port_.reset();
    if (qemu_) qemu_->stop();
  }

  // Services the link (heartbeats flow) until pred() holds, every 5 ms of wall time.
  [[nodiscard]] bool service_until(const std::function<bool()>& pred,
                                   core::Nanos deadline = kStepDeadline) {
    const core::Nanos end = clock_.now_ns() + deadline;
    while (clock_.now_ns() < end) {
      link_->service();
      if (pred()) return true;
      nap_ms(5);
    }
    return false;
  }

  // Streams {left, right} every 10 ms of wall time (heartbeats go out as well) until pred().
  [[nodiscard]] bool stream_until(std::int32_t left, std::int32_t right,
                                  const std::function<bool()>& pred,
                                  core::Nanos deadline = kStepDeadline) {
    const core::Nanos end = clock_.now_ns() + deadline;
    while (clock_.now_ns() < end) {
      if (auto s = link_->motors().set_velocity({left, right}); !s) {
        ADD_FAILURE() << "set_velocity: " << s.error().message;
        return false;
      }
      for (int i = 0; i < 2; ++i) {
        link_->service();
        if (pred()) return true;
        nap_ms(5);
      }
    }
    return false;
  }

  // Waits for a Status the node sent after this call (each one is a fresh snapshot).
  [[nodiscard]] std::optional<proto::Status> next_status(bool stream = false) {
    const std::uint32_t after = link_->mcu_status() ? link_->mcu_status()->uptime_ms : 0;
    const bool had = link_->mcu_status().has_value();
    const auto fresh = [&] {
      return link_->mcu_status() && (!had || link_->mcu_status()->uptime_ms > after);
    };
    const bool ok = stream ? stream_until(100, 100, fresh) : service_until(fresh);
    if (!ok) return std::nullopt;
    return link_->mcu_status();
  }

  // The node's own time: the stamp of its last MotorState, in us.
  [[nodiscard]] std::uint32_t node_us() const {
    return link_->mcu_motor_state() ? link_->mcu_motor_state()->stamp_us : 0;
  }

  // Enables the motors and streams a command for emulated_ms of the node's time.
  void enable_and_stream(int emulated_ms) {
    ASSERT_TRUE(service_until([&] { return link_->mcu_motor_state().has_value(); }));
    ASSERT_TRUE(link_->motors().enable().ok());
    const std::uint32_t from = node_us();
    ASSERT_TRUE(stream_until(100, 100, [&] {
      return static_cast<std::int32_t>(node_us() - from) >= emulated_ms * 1000;
    }));
  }

  // Reads and decodes the node's reports without sending anything (no heartbeat, no
  // command): the node sees a host that hung. Stops when on_frame returns true.
  [[nodiscard]] bool listen_silently(const std::function<bool(const proto::Frame&)>& on_frame) {
    proto::FrameDecoder decoder;
    const core::Nanos end = clock_.now_ns() + kStepDeadline;
    while (clock_.now_ns() < end) {
      std::array<std::uint8_t, 256> buf{};
      auto r = port_->read(buf, 5 * core::kNanosPerMilli);
      if (!r.ok()) continue;
      std::span<const std::uint8_t> in(buf.data(), r.value());
      while (!in.empty()) {
        proto::Frame f;
        const auto step = decoder.feed(in, f);
        in = in.subspan(step.consumed);
        if (step.frame_ended && step.error == proto::FrameError::kNone && on_frame(f)) return true;
      }
    }
    return false;
  }

  core::MonotonicClock clock_;
  std::unique_ptr<test::QemuMachine> qemu_;
  std::unique_ptr<linux_hal::TermiosSerialPort> port_;
  std::unique_ptr<McuLink> link_;
};

TEST_F(QemuFirmwareTest, AgreesTheVersionAndReportsThePeripheralsTheEmulatorLacks) {
  EXPECT_TRUE(link_->connected());
  EXPECT_EQ(link_->ranges().count(), 4u);
  // The first Status after the handshake has seen a ranger cycle (60 ms of node time).
  std::optional<proto::Status> st;
  ASSERT_TRUE(service_until([&] {
    st = link_->mcu_status();
    return st && st->uptime_ms >= 100;
  }));
  // I2C1 is not modelled: WHO_AM_I times out, the IMU is reported missing, no ImuReport.
  EXPECT_NE(st->faults & proto::kNodeFaultImuMissing, 0);
  auto imu = link_->imu().read();
  ASSERT_FALSE(imu.ok());
  EXPECT_EQ(imu.error().code, core::ErrorCode::kWouldBlock);
  // TIM2 input capture sees no echo edges (no GPIO model): every ranger reports a fault.
  EXPECT_NE(st->faults & proto::kNodeFaultRanger, 0);
  std::array<RangeReading, 4> r{};
  ASSERT_TRUE(link_->ranges().read(r).ok());
  for (const auto& reading : r) EXPECT_EQ(reading.status, RangeStatus::kFault);
  // RCC is not modelled: RCC_CSR reads 0, so no reset flag and the cause is unknown.
  EXPECT_EQ(st->reset_cause, static_cast<std::uint8_t>(proto::ResetCause::kUnknown));
  EXPECT_EQ(st->failsafe, static_cast<std::uint8_t>(proto::FailsafeState::kDisarmed));
  // QEMU connects the pty before the firmware enables its USART, so the host's hellos sent
  // meanwhile are lost, and the one in flight when reception starts can arrive cut: at
  // most one frame error at boot (seen on a loaded machine), and none after it.
  const std::uint32_t boot_errors = frame_errors(*st);
  EXPECT_LE(boot_errors, 1u);
  const std::optional<proto::Status> later = next_status();
  ASSERT_TRUE(later.has_value());
  EXPECT_EQ(frame_errors(*later), boot_errors) << "frame errors after the handshake";
  // TIM4 (left encoder) is modelled as a plain up-counter at the 1 GHz timer clock, not in
  // encoder mode: the count jumps are implausible, the left encoder faults and both
  // outputs stay 0. TIM8 (right encoder) is absent and reads 0: frozen, but never driven.
  const auto& ms = link_->mcu_motor_state();
  ASSERT_TRUE(ms.has_value());
  EXPECT_EQ(ms->left_faults & proto::kFaultEncoder, proto::kFaultEncoder);
  EXPECT_EQ(ms->right_faults & proto::kFaultEncoder, 0);
  EXPECT_EQ(ms->right_encoder_counts, 0);
  EXPECT_EQ(ms->left_duty_q15, 0);
  EXPECT_EQ(ms->right_duty_q15, 0);

  // The emulated clock's rate against the wall clock, over one second of node time.
  const std::uint32_t up0 = st->uptime_ms;
  const core::Nanos w0 = clock_.now_ns();
  ASSERT_TRUE(service_until([&] { return link_->mcu_status()->uptime_ms >= up0 + 1000; }));
  std::printf("[qemu] emulated/wall time: %.2f\n",
              static_cast<double>(link_->mcu_status()->uptime_ms - up0) * 1e6 /
                  static_cast<double>(clock_.now_ns() - w0));
}

TEST_F(QemuFirmwareTest, FollowsStreamedCommandsWhileHeartbeatsFlow) {
  // The frame errors at boot (at most one cut hello, see above); streaming adds none.
  ASSERT_TRUE(service_until([&] { return link_->mcu_status().has_value(); }));
  const std::uint32_t boot_errors = frame_errors(*link_->mcu_status());
  EXPECT_LE(boot_errors, 1u);
  enable_and_stream(400);
  const auto ms = link_->mcu_motor_state();
  ASSERT_TRUE(ms.has_value());
  EXPECT_NE(ms->flags & proto::kStateEnabled, 0);
  // Every command is acted on: once the stream stops, the node has applied the last one.
  EXPECT_GT(link_->last_command_seq(), 10);
  ASSERT_TRUE(service_until(
      [&] { return link_->mcu_motor_state()->applied_seq == link_->last_command_seq(); }));
  const auto st = next_status();
  ASSERT_TRUE(st.has_value());

  EXPECT_EQ(st->failsafe, static_cast<std::uint8_t>(proto::FailsafeState::kActive));
  EXPECT_EQ(st->heartbeat_timeouts, 0);
  EXPECT_EQ(st->rejected_commands, 0);
  EXPECT_EQ(frame_errors(*st), boot_errors);
}

TEST_F(QemuFirmwareTest, FailsafeEngagesWithinTheTimeoutOfNodeTimeWhenHeartbeatsStop) {
  enable_and_stream(300);
  ASSERT_NE(link_->mcu_motor_state()->flags & proto::kStateEnabled, 0);
  // The last frame is a command: set_velocity() services the link first (reads, then sends
  // a heartbeat when one is due), so the node's last heartbeat came no later than it.
  ASSERT_TRUE(link_->motors().set_velocity({100, 100}).ok());
  const std::uint16_t last_seq = link_->last_command_seq();
  // The host hangs: nothing more is sent. Watch the node's MotorState reports (50 Hz).
  // silent_from_us: the node's stamp on the last report read before the host went quiet;
  // the host's last heartbeat left at most one heartbeat period (20 ms) before that, so the
  // time-out cannot come sooner than 80 ms after it. It can come much later: on a loaded
  // machine the host reads the reports late (QEMU runs on while the host waits for a CPU)
  // and the last one it read is old. applied_us, the stamp of the first report that shows
  // the last command applied, is no earlier than the last heartbeat: the upper bound.
  const std::uint32_t silent_from_us = node_us();
  std::uint32_t applied_us = 0;
  bool applied = false;
  std::uint32_t last_enabled_us = silent_from_us;
  std::uint32_t failsafe_us = 0;
  ASSERT_TRUE(listen_silently([&](const proto::Frame& f) {
    proto::MotorState m;
    if (!decode_message(f, m)) return false;
    if (!applied && m.applied_seq == last_seq) {
      applied = true;
      applied_us = m.stamp_us;
    }
    if (m.flags & proto::kStateEnabled) last_enabled_us = m.stamp_us;
    if ((m.flags & proto::kStateFailsafe) == 0) return false;
    failsafe_us = m.stamp_us;
    EXPECT_NE(m.left_faults & proto::kFaultCommLost, 0);
    return true;
  }));
  ASSERT_TRUE(applied) << "no report showed the last command (seq " << last_seq << ") applied";
  const auto gap_us = static_cast<std::int32_t>(failsafe_us - silent_from_us);
  const auto gap_applied_us = static_cast<std::int32_t>(failsafe_us - applied_us);
  std::printf(
      "[qemu] first failsafe report: %d us node time after the last report read, %d us after "
      "the last command was applied (last enabled report %d us before it)\n",
      gap_us, gap_applied_us, static_cast<std::int32_t>(failsafe_us - last_enabled_us));
  // 100 ms time-out after the last heartbeat, seen within one more 20 ms report period.
  EXPECT_GE(gap_us, 100'000 - 20'000);
  EXPECT_LE(gap_applied_us, 100'000 + 20'000 + 5'000);

  // Heartbeats return: the node stays disarmed and counts one time-out, until enabled.
  std::optional<proto::Status> st;
  ASSERT_TRUE(service_until([&] {
    st = link_->mcu_status();
    return st && st->heartbeat_timeouts >= 1 &&
           st->failsafe == static_cast<std::uint8_t>(proto::FailsafeState::kDisarmed);
  })) << "last Status: failsafe "
      << int{st->failsafe} << ", heartbeat time-outs " << st->heartbeat_timeouts << ", rejected "
      << st->rejected_commands << ", connected " << link_->connected() << ", MCU restarts "
      << link_->mcu_restarts();
  EXPECT_EQ(st->heartbeat_timeouts, 1);
  ASSERT_TRUE(service_until([&] {
    const auto& m = link_->mcu_motor_state();
    return m && (m->flags & proto::kStateFailsafe) == 0 && m->left_duty_q15 == 0 &&
           m->right_duty_q15 == 0;
  }));
  auto state = link_->motors().state();
  ASSERT_TRUE(state.ok());
  EXPECT_FALSE(state->enabled);
  EXPECT_EQ(link_->motors().set_velocity({100, 100}).error().code, core::ErrorCode::kStopped);

  ASSERT_TRUE(link_->motors().enable().ok());
  ASSERT_TRUE(stream_until(
      100, 100, [&] { return (link_->mcu_motor_state()->flags & proto::kStateEnabled) != 0; }));
}

TEST_F(QemuFirmwareTest, CorruptedFramesAreCountedAndNeverActedOn) {
  enable_and_stream(100);
  const auto before = next_status(true);
  ASSERT_TRUE(before.has_value());

  std::vector<std::uint8_t> junk;
  // Byte by byte: GCC 12 at -O3 reports a false -Warray-bounds on vector::insert of a span
  // here, which breaks the release build under -Werror.
  const auto add = [&](std::span<const std::uint8_t> b) {
    for (const std::uint8_t c : b) junk.push_back(c);
  };
  // Broken stuffing: a COBS code byte that points past the frame's end.
  const std::array<std::uint8_t, 5> bad_cobs{0x00, 0x05, 0x01, 0x10, 0x00};
  add(bad_cobs);
  // A valid stop command with one bit flipped: a CRC error, so it must not stop the robot
  // either (the e-stop path needs a well-formed frame).
  std::array<std::uint8_t, proto::kMaxWireFrameSize> wire{};
  const proto::MotorCommand estop{static_cast<std::uint16_t>(link_->last_command_seq() + 500), 0, 0,
                                  proto::kCommandEstop, 0};
  std::size_t n = proto::encode_message(estop, 0x55, wire);
  ASSERT_GT(n, 6u);
  wire[4] ^= 0x01;
  add(std::span<const std::uint8_t>(wire.data(), n));
  // A command at a protocol version the node does not speak.
  std::array<std::uint8_t, proto::MotorCommand::kPayloadSize> payload{};
  proto::encode(estop, std::span<std::uint8_t, proto::MotorCommand::kPayloadSize>(payload));
  n = proto::encode_frame(proto::MessageType::kMotorCommand, 0x56, payload, wire, 9);
  add(std::span<const std::uint8_t>(wire.data(), n));
  // An unknown message type with a valid CRC.
  n = proto::encode_frame(static_cast<proto::MessageType>(0x7E), 0x57, payload, wire);
  add(std::span<const std::uint8_t>(wire.data(), n));
  // 100 bytes without a delimiter: longer than any legal frame.
  junk.insert(junk.end(), 100, 0x42);
  junk.push_back(0x00);
  // A well-formed command beyond max_speed with a fresh seq: refused by the node's limits.
  const proto::MotorCommand too_fast{static_cast<std::uint16_t>(link_->last_command_seq() + 600),
                                     30000, 30000, proto::kCommandEnable, 0};
  n = proto::encode_message(too_fast, 0x58, wire);
  add(std::span<const std::uint8_t>(wire.data(), n));
  ASSERT_TRUE(port_->write(junk).ok());

  const std::uint16_t seq_at_junk = link_->last_command_seq();
  std::optional<proto::Status> st;
  ASSERT_TRUE(stream_until(100, 100, [&] {
    st = link_->mcu_status();
    return st->uptime_ms > before->uptime_ms && st->oversized_frames > before->oversized_frames &&
           link_->mcu_motor_state()->applied_seq > seq_at_junk;
  }));
  EXPECT_GE(st->cobs_errors, before->cobs_errors + 1);
  EXPECT_GE(st->crc_errors, before->crc_errors + 1);
  EXPECT_GE(st->wrong_version, before->wrong_version + 1);
  EXPECT_GE(st->unknown_type, before->unknown_type + 1);
  EXPECT_GE(st->oversized_frames, before->oversized_frames + 1);
  EXPECT_GE(st->rejected_commands, before->rejected_commands + 1);
  // The session went on: still active, later commands applied, no e-stop latched.
  EXPECT_EQ(st->failsafe, static_cast<std::uint8_t>(proto::FailsafeState::kActive));
  EXPECT_EQ(link_->mcu_motor_state()->flags & proto::kStateEstop, 0);
  EXPECT_TRUE(link_->connected());
}

}  // namespace
}  // namespace ge::hal::mcu

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ge::hal::mcu::g_qemu = ge::test::find_on_path("qemu-system-arm");
  if (ge::hal::mcu::g_qemu.empty()) {
    std::printf(
        "SKIP: qemu-system-arm not found on PATH (Debian package qemu-system-arm; "
        "scripts/setup installs it)\n");
    return 77;
  }
  return RUN_ALL_TESTS();
}
