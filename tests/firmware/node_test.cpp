// The node end to end on simulated peripherals, driven through its link with real frames:
// handshake, failsafe timing, e-stop, and bad input that must be counted and never acted on.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "firmware/core/node.hpp"
#include "firmware/virtual/sim_peripherals.hpp"
#include "proto/frame.hpp"

namespace ge::firmware {
namespace {

using proto::FailsafeState;

class NodeTest : public ::testing::Test {
 protected:
  NodeTest() { node_.start(); }

  static BoardInfo make_board() {
    BoardInfo b;
    b.build_id = 77;
    b.reset_cause = proto::ResetCause::kIndependentWatchdog;
    return b;
  }

  template <typename M>
  void send(const M& m) {
    std::array<std::uint8_t, proto::kMaxWireFrameSize> w{};
    const std::size_t n = proto::encode_message(m, host_seq_++, w);
    ASSERT_TRUE(link_.push_rx(std::span<const std::uint8_t>(w.data(), n)));
  }
  void send_raw(const std::vector<std::uint8_t>& bytes) { ASSERT_TRUE(link_.push_rx(bytes)); }

  // Steps world and node in 250 us polls; collects what the node sent.
  void run_ms(int ms) {
    for (int i = 0; i < ms * 4; ++i) {
      clock_.advance_us(250);
      drive_.step(250e-6);
      imu_.set_state(0.0, 0.0, 0.0, 0.0, 0.0);
      node_.poll();
      drain();
    }
  }
  void drain() {
    std::array<std::uint8_t, 256> buf{};
    for (std::size_t n; (n = link_.take_tx(buf)) > 0;) {
      std::span<const std::uint8_t> in(buf.data(), n);
      while (!in.empty()) {
        proto::Frame f;
        const auto step = host_decoder_.feed(in, f);
        in = in.subspan(step.consumed);
        if (step.frame_ended && step.error == proto::FrameError::kNone) received_.push_back(f);
      }
    }
  }
  template <typename M>
  bool last(M& out) const {
    for (auto it = received_.rbegin(); it != received_.rend(); ++it)
      if (proto::decode_message(*it, out)) return true;
    return false;
  }
  void handshake() {
    send(proto::Hello{proto::kProtocolVersion, proto::kMinProtocolVersion, 0, 0, 1});
    run_ms(1);
    ASSERT_TRUE(node_.session_agreed());
  }
  void heartbeat() { send(proto::Heartbeat{++hb_seq_, 0}); }
  void command(std::int16_t l, std::int16_t r, std::uint8_t flags = proto::kCommandEnable) {
    send(proto::MotorCommand{++cmd_seq_, l, r, flags, 0});
  }
  // Heartbeats every 20 ms and the same command, for ms milliseconds.
  void drive_for_ms(int ms, std::int16_t speed) {
    for (int t = 0; t < ms; t += 20) {
      heartbeat();
      command(speed, speed);
      run_ms(20);
    }
  }

  sim::SimClock clock_;
  sim::SimByteLink link_;
  sim::SimRangers rangers_{clock_};
  sim::SimMpu6050 imu_;
  sim::SimDrive drive_;
  sim::SimInput estop_;
  BoardInfo board_ = make_board();
  Node node_{NodePeripherals{clock_, link_, rangers_, rangers_, imu_, drive_, drive_, estop_},
             board_};
  proto::FrameDecoder host_decoder_;
  std::vector<proto::Frame> received_;
  std::uint8_t host_seq_ = 0;
  std::uint32_t hb_seq_ = 0;
  std::uint16_t cmd_seq_ = 0;
};

TEST_F(NodeTest, AnnouncesItselfWithHelloAndResetCauseAtStart) {
  drain();
  proto::Hello h;
  ASSERT_TRUE(last(h));
  EXPECT_EQ(h.role, static_cast<std::uint8_t>(proto::Role::kMcu));
  EXPECT_EQ(h.protocol_version, proto::kProtocolVersion);
  proto::Status s;
  ASSERT_TRUE(last(s));
  EXPECT_EQ(s.reset_cause, static_cast<std::uint8_t>(proto::ResetCause::kIndependentWatchdog));
}

TEST_F(NodeTest, DrivesAfterHandshakeHeartbeatAndEnable) {
  handshake();
  drive_for_ms(600, 400);
  EXPECT_EQ(node_.failsafe_state(), FailsafeState::kActive);
  EXPECT_NEAR(drive_.speed_mm_s(Side::kLeft), 400.0, 20.0);
  proto::MotorState ms;
  ASSERT_TRUE(last(ms));
  EXPECT_NEAR(ms.left_velocity_mm_s, 400, 25);
  EXPECT_EQ(ms.applied_seq, cmd_seq_);
  EXPECT_TRUE(ms.flags & proto::kStateEnabled);
}

TEST_F(NodeTest, CommandsBeforeTheHandshakeAreRejected) {
  heartbeat();
  command(300, 300);
  run_ms(100);
  EXPECT_EQ(node_.failsafe_state(), FailsafeState::kDisarmed);
  EXPECT_EQ(drive_.duty_q15(Side::kLeft), 0);
  EXPECT_EQ(node_.link_stats().rejected_commands, 2u);
}

TEST_F(NodeTest, FailsafeEngagesWithin100msOfTheLastHeartbeatAndRampsToStop) {
  handshake();
  drive_for_ms(600, 600);
  const std::uint32_t last_hb_us = clock_.now_us() - 20'000;  // sent at the start of the last 20 ms
  // Commands keep coming, heartbeats do not: commands alone must not keep it alive.
  std::uint32_t engaged_us = 0;
  for (int i = 0; i < 200 && engaged_us == 0; ++i) {
    if (i % 20 == 0) command(600, 600);
    run_ms(1);
    if (node_.failsafe_state() == FailsafeState::kCommLost) engaged_us = clock_.now_us();
  }
  ASSERT_NE(engaged_us, 0u);
  EXPECT_LE(engaged_us - last_hb_us, 100'000u + 1'000u);  // one 1 kHz tick of latency
  EXPECT_GE(engaged_us - last_hb_us, 99'000u);
  // Set-point ramp at the 3000 mm/s^2 failsafe deceleration: 600 mm/s -> 0 in 200 ms; the
  // loop follows ~60 ms behind; at rest the outputs are released.
  run_ms(400);
  EXPECT_LT(std::fabs(drive_.speed_mm_s(Side::kLeft)), 25.0);
  EXPECT_EQ(drive_.duty_q15(Side::kLeft), 0);
  proto::MotorState ms;
  ASSERT_TRUE(last(ms));
  EXPECT_TRUE(ms.left_faults & proto::kFaultCommLost);
}

TEST_F(NodeTest, HeartbeatReturningDoesNotRestartTheMotorsWithoutANewEnable) {
  handshake();
  drive_for_ms(300, 500);
  run_ms(400);  // silence: failsafe, stopped
  ASSERT_EQ(node_.failsafe_state(), FailsafeState::kCommLost);
  heartbeat();
  run_ms(50);
  EXPECT_EQ(node_.failsafe_state(), FailsafeState::kDisarmed);
  EXPECT_EQ(drive_.duty_q15(Side::kLeft), 0);
}

TEST_F(NodeTest, EstopInputCutsTheOutputsAtOnceAndLatches) {
  handshake();
  drive_for_ms(400, 600);
  ASSERT_NE(drive_.duty_q15(Side::kLeft), 0);
  estop_.set(true);
  clock_.advance_us(1000);
  node_.poll();  // the next tick
  EXPECT_EQ(drive_.duty_q15(Side::kLeft), 0);
  EXPECT_EQ(drive_.duty_q15(Side::kRight), 0);
  EXPECT_EQ(node_.failsafe_state(), FailsafeState::kEstop);
  estop_.set(false);
  drive_for_ms(100, 600);  // still latched: enable alone does not release it
  EXPECT_EQ(node_.failsafe_state(), FailsafeState::kEstop);
  EXPECT_EQ(drive_.duty_q15(Side::kLeft), 0);
  heartbeat();
  command(0, 0, proto::kCommandClearFaults);
  run_ms(5);
  EXPECT_EQ(node_.failsafe_state(), FailsafeState::kDisarmed);
}

TEST_F(NodeTest, EstopCommandIsObeyedEvenWithAStaleSequenceNumber) {
  handshake();
  drive_for_ms(300, 500);
  send(proto::MotorCommand{1, 0, 0, proto::kCommandEstop, 0});  // seq 1: long stale
  run_ms(1);
  EXPECT_EQ(node_.failsafe_state(), FailsafeState::kEstop);
  EXPECT_EQ(drive_.duty_q15(Side::kLeft), 0);
}

TEST_F(NodeTest, CommandsOutsideTheLimitsAreRejectedAndNotActedOn) {
  handshake();
  heartbeat();
  command(1001, 0);  // max 1000 mm/s by default
  command(0, -5000);
  run_ms(50);
  EXPECT_EQ(drive_.duty_q15(Side::kLeft), 0);
  EXPECT_EQ(node_.failsafe_state(), FailsafeState::kDisarmed);
  EXPECT_EQ(node_.link_stats().rejected_commands, 2u);
}

TEST_F(NodeTest, StaleOrDuplicatedCommandsAndHeartbeatsAreRejected) {
  handshake();
  drive_for_ms(100, 200);
  const auto before = node_.link_stats().rejected_commands;
  send(proto::MotorCommand{cmd_seq_, 900, 900, proto::kCommandEnable, 0});  // duplicate seq
  send(proto::Heartbeat{hb_seq_, 0});                                       // replayed
  run_ms(5);
  EXPECT_EQ(node_.link_stats().rejected_commands, before + 2);
  EXPECT_LT(node_.motors().setpoint_mm_s(Side::kLeft), 300);
}

TEST_F(NodeTest, BrokenFramesAreCountedAndNeverActedOn) {
  handshake();
  heartbeat();
  std::array<std::uint8_t, proto::kMaxWireFrameSize> w{};
  // No zero byte in header or payload, so the COBS form is one block and byte 6 is data.
  const proto::MotorCommand cmd{0x0101, 0x0202, 0x0303, proto::kCommandEnable, 5};
  std::size_t n = proto::encode_message(cmd, 50, w);
  std::vector<std::uint8_t> good(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(n));
  ASSERT_EQ(good[1], n - 2);  // a single COBS block
  auto crc_bad = good;
  crc_bad[6] ^= 0x40;
  send_raw(crc_bad);                                                    // CRC error
  send_raw(std::vector<std::uint8_t>(good.begin(), good.begin() + 7));  // truncated...
  send_raw({0x00});                                                     // ...and closed
  send_raw(std::vector<std::uint8_t>(300, 0x5A));                       // oversized
  send_raw({0x00, 0xDE, 0xAD, 0xBE, 0xEF, 0x00});                       // garbage
  std::array<std::uint8_t, 8> payload{};
  encode(cmd, std::span<std::uint8_t, 8>(payload));
  n = proto::encode_frame(proto::MessageType::kMotorCommand, 51, payload, w, 9);  // version 9
  send_raw(std::vector<std::uint8_t>(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(n)));
  host_seq_ = static_cast<std::uint8_t>(host_seq_ + 10);  // frames "lost" on the way
  heartbeat();
  run_ms(100);
  EXPECT_EQ(drive_.duty_q15(Side::kLeft), 0);
  EXPECT_EQ(node_.failsafe_state(), FailsafeState::kDisarmed);
  const auto& s = node_.link_stats();
  EXPECT_EQ(s.crc_errors, 1u);
  EXPECT_EQ(s.oversized_frames, 1u);
  EXPECT_EQ(s.wrong_version, 1u);
  EXPECT_GE(s.cobs_errors + s.bad_length + s.crc_errors, 3u);  // truncated + garbage
  EXPECT_GE(s.sequence_gaps, 1u);                              // frame seq jumped to 50
  run_ms(500);
  proto::Status st;
  ASSERT_TRUE(last(st));
  EXPECT_EQ(st.crc_errors, s.crc_errors);
  EXPECT_EQ(st.wrong_version, 1);
  EXPECT_EQ(st.oversized_frames, 1);
}

TEST_F(NodeTest, HelloAskingForAnotherVersionIsRefused) {
  send(proto::Hello{7, 5, 0, 0, 1});
  run_ms(1);
  EXPECT_FALSE(node_.session_agreed());
  EXPECT_TRUE(node_.faults() & proto::kNodeFaultVersion);
  heartbeat();
  command(300, 300);
  run_ms(50);
  EXPECT_EQ(drive_.duty_q15(Side::kLeft), 0);
}

TEST_F(NodeTest, ConfigWithinLimitsIsAppliedAndOutsideIsRejected) {
  handshake();
  proto::Config c = to_message(node_.config());
  c.max_speed_mm_s = 1500;
  c.seq = 3;
  send(c);
  run_ms(1);
  EXPECT_EQ(node_.config().max_speed_mm_s, 1500);
  EXPECT_EQ(node_.config().seq, 3);
  proto::Config bad = c;
  bad.heartbeat_timeout_ms = 500;  // looser than the 100 ms failsafe: refused
  bad.seq = 4;
  send(bad);
  run_ms(1);
  EXPECT_EQ(node_.config().seq, 3);
  EXPECT_EQ(node_.config().heartbeat_timeout_us, 100'000u);
  EXPECT_EQ(node_.link_stats().rejected_commands, 1u);
}

TEST_F(NodeTest, ReportsRangesEveryCycleAndAttitude) {
  rangers_.set_distance_mm(0, 700);
  rangers_.set_distance_mm(1, 0);
  run_ms(130);
  proto::RangeReport r;
  ASSERT_TRUE(last(r));
  EXPECT_EQ(r.count, 4);
  EXPECT_EQ(r.rangers[0].status, static_cast<std::uint8_t>(proto::RangeStatus::kValid));
  EXPECT_NEAR(r.rangers[0].range_mm, 700, 2);
  EXPECT_EQ(r.rangers[1].status, static_cast<std::uint8_t>(proto::RangeStatus::kNoEcho));
  proto::ImuReport imu;
  ASSERT_TRUE(last(imu));
  EXPECT_TRUE(imu.flags & proto::kImuAttitudeValid);
  EXPECT_NEAR(imu.accel_z_mg, 1000, 2);
  EXPECT_NEAR(imu.roll_mrad, 0, 2);
}

TEST_F(NodeTest, AFullTransmitterDropsWholeFramesOnly) {
  link_.set_tx_limit(20);  // less than a MotorState frame
  run_ms(100);
  link_.set_tx_limit(sim::SimByteLink::kCapacity);
  const auto errors_before = host_decoder_.stats().frame_errors();
  run_ms(100);
  EXPECT_GT(node_.link_stats().tx_dropped, 0u);
  EXPECT_EQ(host_decoder_.stats().frame_errors(), errors_before);
}

}  // namespace
}  // namespace ge::firmware
