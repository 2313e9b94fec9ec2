// The host's MCU link driver (hal/mcu) against the real node logic: in lockstep over a
// MockSerialPort and over a real pseudo-terminal, and against the virtual MCU program over a
// pseudo-terminal in real time (only checks that hold under any scheduling).
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cerrno>
#include <cstdio>
#include <ctime>

#include "firmware/core/node.hpp"
#include "firmware/virtual/sim_peripherals.hpp"
#include "hal/mcu/mcu_link.hpp"
#include "hal/mock/mock_serial_port.hpp"

namespace ge::hal::mcu {
namespace {

using firmware::Side;

class McuLinkLockstepTest : public ::testing::Test {
 protected:
  McuLinkLockstepTest() {
    rangers_.set_distance_mm(0, 900);
    node_.start();
  }
  // Advances both clocks by 250 us steps, moving bytes both ways, for ms milliseconds.
  void run_ms(int ms, bool host_services = true) {
    for (int i = 0; i < ms * 4; ++i) {
      clock_.advance(250 * core::kNanosPerMicro);
      mcu_clock_.advance_us(250);
      drive_.step(250e-6);
      imu_.set_state(0.1, 0.0, 0.0, 0.0, 0.0);
      std::array<std::uint8_t, 512> buf{};
      const std::size_t n = port_.take_written(buf);
      ASSERT_TRUE(mcu_link_.push_rx(std::span<const std::uint8_t>(buf.data(), n)));
      node_.poll();
      const std::size_t m = mcu_link_.take_tx(buf);
      ASSERT_TRUE(port_.inject(std::span<const std::uint8_t>(buf.data(), m)).ok());
      if (host_services) link_.service();
    }
  }
  void connect() {
    ASSERT_TRUE(link_.begin_connect().ok());
    run_ms(5);
    ASSERT_TRUE(link_.connected());
  }

  core::ManualClock clock_;
  mock::MockSerialPort port_{8192};
  McuLink link_{port_, clock_};
  firmware::sim::SimClock mcu_clock_;
  firmware::sim::SimByteLink mcu_link_;
  firmware::sim::SimRangers rangers_{mcu_clock_};
  firmware::sim::SimMpu6050 imu_;
  firmware::sim::SimDrive drive_;
  firmware::sim::SimInput estop_;
  firmware::Node node_{firmware::NodePeripherals{mcu_clock_, mcu_link_, rangers_, rangers_, imu_,
                                                 drive_, drive_, estop_},
                       firmware::BoardInfo{}};
};

TEST_F(McuLinkLockstepTest, ConnectsDrivesAndReadsAllThreeFaces) {
  connect();
  ASSERT_TRUE(link_.motors().enable().ok());
  for (int i = 0; i < 50; ++i) {
    ASSERT_TRUE(link_.motors().set_velocity({300, -300}).ok());
    run_ms(10);
  }
  auto st = link_.motors().state();
  ASSERT_TRUE(st.ok());
  EXPECT_TRUE(st->enabled);
  EXPECT_NEAR(st->velocity_mm_s[0], 300, 25);
  EXPECT_NEAR(st->velocity_mm_s[1], -300, 25);
  std::array<RangeReading, 4> r{};
  ASSERT_EQ(link_.ranges().count(), 4u);
  ASSERT_TRUE(link_.ranges().read(r).ok());
  EXPECT_EQ(r[0].status, RangeStatus::kValid);
  EXPECT_NEAR(r[0].range_mm, 900, 2);
  auto imu = link_.imu().read();
  ASSERT_TRUE(imu.ok());
  EXPECT_TRUE(imu->attitude_valid);
  EXPECT_NEAR(imu->roll_mrad, 100, 5);
  EXPECT_NEAR(imu->accel_mm_s2[2], 9758, 60);  // cos(0.1) g
}

TEST_F(McuLinkLockstepTest, RefusesCommandsBeyondItsLimitBeforeSendingThem) {
  connect();
  ASSERT_TRUE(link_.motors().enable().ok());
  EXPECT_EQ(link_.motors().set_velocity({1500, 0}).error().code, core::ErrorCode::kOutOfRange);
  EXPECT_EQ(link_.motors().set_velocity({0, 0}).ok(), true);
}

TEST_F(McuLinkLockstepTest, WhenTheHostStopsServicingTheMcuStopsTheRobot) {
  connect();
  ASSERT_TRUE(link_.motors().enable().ok());
  for (int i = 0; i < 40; ++i) {
    ASSERT_TRUE(link_.motors().set_velocity({500, 500}).ok());
    run_ms(10);
  }
  ASSERT_GT(drive_.speed_mm_s(Side::kLeft), 400.0);
  run_ms(120, false);  // host hangs: no heartbeats
  EXPECT_EQ(node_.failsafe_state(), proto::FailsafeState::kCommLost);
  run_ms(400, false);
  EXPECT_LT(drive_.speed_mm_s(Side::kLeft), 25.0);
  auto st = link_.motors().state();
  ASSERT_TRUE(st.ok());
  EXPECT_TRUE(st->faults[0] & kMotorFaultCommLost);
}

TEST_F(McuLinkLockstepTest, SurvivesGarbageOnTheLineBothWays) {
  connect();
  ASSERT_TRUE(port_.inject_garbage(300, 9).ok());  // into the host's input
  const std::array<std::uint8_t, 6> junk{0x00, 0x11, 0x22, 0x33, 0x44, 0x00};
  ASSERT_TRUE(mcu_link_.push_rx(junk));  // into the MCU's input
  ASSERT_TRUE(link_.motors().enable().ok());
  for (int i = 0; i < 30; ++i) {
    ASSERT_TRUE(link_.motors().set_velocity({200, 200}).ok());
    run_ms(10);
  }
  EXPECT_GT(link_.stats().frame_errors(), 0u);
  EXPECT_GT(node_.link_stats().frame_errors(), 0u);
  EXPECT_NEAR(drive_.speed_mm_s(Side::kLeft), 200.0, 20.0);
  ASSERT_TRUE(link_.mcu_status().has_value());
}

TEST(McuLinkHandshakeTest, TheMcusBootHelloAloneDoesNotCompleteTheHandshake) {
  // The MCU's boot Hello and Status (counting no received frame) arrive after the host's
  // Hello was lost: the MCU has no session, so the host must not think it has one.
  core::ManualClock clock;
  mock::MockSerialPort port{4096};
  McuLink link(port, clock);
  ASSERT_TRUE(link.begin_connect().ok());
  std::array<std::uint8_t, proto::kMaxWireFrameSize> wire{};
  const proto::Hello hello{proto::kProtocolVersion, proto::kMinProtocolVersion,
                           static_cast<std::uint8_t>(proto::Role::kMcu), 4, 1};
  proto::Status status;  // rx_frames_ok = 0: the boot Status
  std::size_t n = proto::encode_message(hello, 0, wire);
  ASSERT_TRUE(port.inject(std::span<const std::uint8_t>(wire.data(), n)).ok());
  n = proto::encode_message(status, 1, wire);
  ASSERT_TRUE(port.inject(std::span<const std::uint8_t>(wire.data(), n)).ok());
  link.service();
  EXPECT_FALSE(link.connected());
  // The answer to a Hello it did receive: Hello, then Status counting it.
  status.rx_frames_ok = 1;
  n = proto::encode_message(hello, 2, wire);
  ASSERT_TRUE(port.inject(std::span<const std::uint8_t>(wire.data(), n)).ok());
  n = proto::encode_message(status, 3, wire);
  ASSERT_TRUE(port.inject(std::span<const std::uint8_t>(wire.data(), n)).ok());
  link.service();
  EXPECT_TRUE(link.connected());
  // Its receive counter going back means it restarted: the session is dropped.
  status.rx_frames_ok = 0;
  n = proto::encode_message(status, 4, wire);
  ASSERT_TRUE(port.inject(std::span<const std::uint8_t>(wire.data(), n)).ok());
  link.service();
  EXPECT_FALSE(link.connected());
  EXPECT_EQ(link.mcu_restarts(), 1u);
}

TEST_F(McuLinkLockstepTest, ABlockedWheelUnderHardDriveReportsAnEncoderFaultAndStops) {
  connect();
  ASSERT_TRUE(link_.motors().enable().ok());
  drive_.set_blocked(Side::kLeft, true);
  for (int i = 0; i < 60; ++i) {
    ASSERT_TRUE(link_.motors().set_velocity({500, 500}).ok());
    run_ms(10);
  }
  auto st = link_.motors().state();
  ASSERT_TRUE(st.ok());
  EXPECT_TRUE(st->faults[0] & kMotorFaultEncoder);
  EXPECT_FALSE(st->faults[1] & kMotorFaultEncoder);
  EXPECT_EQ(drive_.duty_q15(Side::kLeft), 0);
  EXPECT_EQ(drive_.duty_q15(Side::kRight), 0);
}

// ---- the node over a real pseudo-terminal, in lockstep ----
//
// The kernel's pty moves the bytes (termios raw mode, as the robot's USB-serial link), but
// time is stepped: each side knows how many bytes the other has written, and a reader
// waits (up to kPtyWaitMs of wall time, a bound never reached) until all of them have crossed the
// pty, so the kernel's deferred tty flush cannot make a run depend on scheduling.

struct PtyPair {
  int master = -1;  // the host's end
  int slave = -1;   // the node's end
  std::uint64_t to_node = 0, node_read = 0;
  std::uint64_t to_host = 0, host_read = 0;
};

// 20 s: a stalled kernel worker on a loaded machine (sanitizer tiers in parallel) must not
// pass for lost bytes; a passing run never waits more than microseconds.
constexpr int kPtyWaitMs = 20'000;

bool write_all(int fd, std::span<const std::uint8_t> data) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EAGAIN) {
      pollfd p{fd, POLLOUT, 0};
      if (::poll(&p, 1, kPtyWaitMs) <= 0) return false;
    } else {
      return false;
    }
  }
  return true;
}

// Reads what is in flight toward this end (in_flight bytes), waiting for all of it.
std::size_t read_in_flight(int fd, std::span<std::uint8_t> buf, std::uint64_t in_flight) {
  const std::size_t want =
      in_flight < buf.size() ? static_cast<std::size_t>(in_flight) : buf.size();
  std::size_t got = 0;
  while (got < want) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, kPtyWaitMs) <= 0) break;  // lost bytes: the test's counts will show it
    const ssize_t n = ::read(fd, buf.data() + got, want - got);
    if (n <= 0 && errno != EAGAIN) break;
    if (n > 0) got += static_cast<std::size_t>(n);
  }
  return got;
}

// The host's SerialPort on the pty master, in lockstep with the node's pump.
class LockstepPtyPort final : public SerialPort {
 public:
  explicit LockstepPtyPort(PtyPair& pty) noexcept : pty_(pty) {}
  [[nodiscard]] core::Status write(std::span<const std::uint8_t> data) noexcept override {
    if (!write_all(pty_.master, data))
      return core::make_error(core::ErrorCode::kIo, "pty write failed", errno);
    pty_.to_node += data.size();
    return {};
  }
  [[nodiscard]] core::Result<std::size_t> read(std::span<std::uint8_t> buf,
                                               core::Nanos) noexcept override {
    // In lockstep nothing arrives while the host waits: only what the node already wrote.
    if (pty_.host_read == pty_.to_host)
      return core::make_error(core::ErrorCode::kWouldBlock, "nothing in flight");
    const std::size_t n = read_in_flight(pty_.master, buf, pty_.to_host - pty_.host_read);
    if (n == 0) return core::make_error(core::ErrorCode::kIo, "pty bytes lost", errno);
    pty_.host_read += n;
    return n;
  }
  void flush_input() noexcept override {}  // nothing is ever left unread in lockstep

 private:
  PtyPair& pty_;
};

class PtyLockstepTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char name[128] = {};
    ASSERT_EQ(openpty(&pty_.master, &pty_.slave, name, nullptr, nullptr), 0);
    for (const int fd : {pty_.master, pty_.slave}) {
      termios t{};
      tcgetattr(fd, &t);
      cfmakeraw(&t);
      tcsetattr(fd, TCSANOW, &t);
      fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
    }
    rangers_.set_distance_mm(0, 500);
    rangers_.set_distance_mm(2, 0);
    node_.start();
  }
  void TearDown() override {
    if (pty_.master >= 0) ::close(pty_.master);
    if (pty_.slave >= 0) ::close(pty_.slave);
  }
  // 250 us steps of both clocks for ms milliseconds; the node's main loop, pumping its
  // UART from the pty slave.
  void run_ms(int ms, bool host_services = true) {
    for (int i = 0; i < ms * 4; ++i) {
      clock_.advance(250 * core::kNanosPerMicro);
      mcu_clock_.advance_us(250);
      drive_.step(250e-6);
      imu_.set_state(0.0, 0.05, 0.0, 0.0, 0.0);
      std::array<std::uint8_t, 512> buf{};
      while (pty_.node_read < pty_.to_node) {
        const std::size_t n = read_in_flight(pty_.slave, buf, pty_.to_node - pty_.node_read);
        ASSERT_GT(n, 0u) << "bytes to the node lost in the pty";
        pty_.node_read += n;
        ASSERT_TRUE(mcu_link_.push_rx(std::span<const std::uint8_t>(buf.data(), n)));
      }
      node_.poll();
      const std::size_t m = mcu_link_.take_tx(buf);
      ASSERT_TRUE(write_all(pty_.slave, std::span<const std::uint8_t>(buf.data(), m)));
      pty_.to_host += m;
      if (host_services) link_.service();
    }
  }

  PtyPair pty_;
  core::ManualClock clock_;
  LockstepPtyPort port_{pty_};
  McuLink link_{port_, clock_};
  firmware::sim::SimClock mcu_clock_;
  firmware::sim::SimByteLink mcu_link_;
  firmware::sim::SimRangers rangers_{mcu_clock_};
  firmware::sim::SimMpu6050 imu_;
  firmware::sim::SimDrive drive_;
  firmware::sim::SimInput estop_;
  firmware::Node node_{firmware::NodePeripherals{mcu_clock_, mcu_link_, rangers_, rangers_, imu_,
                                                 drive_, drive_, estop_},
                       firmware::BoardInfo{}};
};

TEST_F(PtyLockstepTest, HostDriverAgreesVersionDrivesSeesFailsafeAndSurvivesCorruption) {
  ASSERT_TRUE(link_.begin_connect().ok());
  run_ms(5);
  ASSERT_TRUE(link_.connected());
  ASSERT_TRUE(link_.motors().enable().ok());
  for (int i = 0; i < 60; ++i) {
    ASSERT_TRUE(link_.motors().set_velocity({300, 300}).ok()) << "at " << i * 10 << " ms";
    run_ms(10);
  }
  auto st = link_.motors().state();
  ASSERT_TRUE(st.ok());
  EXPECT_NEAR(st->velocity_mm_s[0], 300, 25);
  EXPECT_NEAR(drive_.speed_mm_s(Side::kLeft), 300.0, 25.0);
  std::array<RangeReading, 4> r{};
  ASSERT_TRUE(link_.ranges().read(r).ok());
  EXPECT_EQ(r[0].status, RangeStatus::kValid);
  EXPECT_NEAR(r[0].range_mm, 500, 2);
  EXPECT_EQ(r[2].status, RangeStatus::kNoEcho);
  auto imu = link_.imu().read();
  ASSERT_TRUE(imu.ok());
  EXPECT_NEAR(imu->pitch_mrad, 50, 5);

  // Corrupted frames from the host: counted by the MCU, the session goes on.
  const std::array<std::uint8_t, 12> junk{0x00, 0x05, 0x01, 0x10, 0xAA, 0x00,
                                          0x03, 0x77, 0x66, 0x55, 0x44, 0x00};
  ASSERT_TRUE(port_.write(junk).ok());
  for (int i = 0; i < 60; ++i) {
    ASSERT_TRUE(link_.motors().set_velocity({300, 300}).ok()) << "at " << i * 10 << " ms";
    run_ms(10);
  }
  ASSERT_TRUE(link_.mcu_status().has_value());
  EXPECT_GE(link_.mcu_status()->cobs_errors + link_.mcu_status()->crc_errors +
                link_.mcu_status()->bad_length,
            2);
  EXPECT_EQ(link_.mcu_status()->heartbeat_timeouts, 0);  // lockstep: no spurious trip
  EXPECT_EQ(link_.mcu_status()->failsafe, static_cast<std::uint8_t>(proto::FailsafeState::kActive));

  // Heartbeats stop for 200 ms: the failsafe engages and the robot stops; when heartbeats
  // return it stays disarmed until the host enables it again.
  // The last heartbeat went out at most 20 ms (the heartbeat period) before the silence.
  run_ms(79, false);
  EXPECT_EQ(node_.failsafe_state(), proto::FailsafeState::kActive);
  run_ms(21, false);
  EXPECT_EQ(node_.failsafe_state(), proto::FailsafeState::kCommLost);
  run_ms(600);
  st = link_.motors().state();
  ASSERT_TRUE(st.ok());
  EXPECT_LT(std::abs(st->velocity_mm_s[0]), 5);
  EXPECT_FALSE(st->enabled);
  EXPECT_EQ(link_.mcu_status()->heartbeat_timeouts, 1);
  EXPECT_EQ(link_.mcu_status()->failsafe,
            static_cast<std::uint8_t>(proto::FailsafeState::kDisarmed));
  EXPECT_EQ(link_.motors().set_velocity({300, 300}).error().code, core::ErrorCode::kStopped);
  EXPECT_EQ(pty_.host_read, pty_.to_host);  // every byte crossed the pty
  EXPECT_EQ(pty_.node_read, pty_.to_node);
}

// ---- the virtual MCU program over a pseudo-terminal, in real time ----

// A SerialPort on a tty file descriptor (the pty master): just enough for this test.
class PtySerialPort final : public SerialPort {
 public:
  explicit PtySerialPort(int fd) noexcept : fd_(fd) {}
  [[nodiscard]] core::Status write(std::span<const std::uint8_t> data) noexcept override {
    if (!write_all(fd_, data))
      return core::make_error(core::ErrorCode::kIo, "pty write failed", errno);
    return {};
  }
  [[nodiscard]] core::Result<std::size_t> read(std::span<std::uint8_t> buf,
                                               core::Nanos timeout_ns) noexcept override {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout_ns / core::kNanosPerMilli)) <= 0)
      return core::make_error(core::ErrorCode::kWouldBlock, "nothing to read");
    const ssize_t n = ::read(fd_, buf.data(), buf.size());
    if (n > 0) return static_cast<std::size_t>(n);
    if (n < 0 && errno == EAGAIN) return core::make_error(core::ErrorCode::kWouldBlock, "nothing");
    return core::make_error(core::ErrorCode::kDisconnected, "pty closed", errno);
  }
  void flush_input() noexcept override { tcflush(fd_, TCIFLUSH); }

 private:
  int fd_;
};

// The ge_virtual_mcu program (the node on its own models, in real time) as a separate
// process. Everything that needs time to be exact (speeds, the 100 ms time-out, no
// spurious trip) is checked in lockstep above; here only what holds however the two
// processes are scheduled: the handshake, reports arriving, corrupted frames counted, and
// a failsafe trip once heartbeats stop. Waits are deadlines (20 s, far beyond the 0.1-0.5 s
// they take on an idle machine and the 5-20x of the sanitizer tiers on a loaded one), never
// fixed sleeps that a loaded machine could outrun; the program lives longer than all of
// them together, and the link's staleness limit is as loose (see link_config()).
class VirtualMcuTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (GE_VIRTUAL_MCU_PATH[0] == '\0') GTEST_SKIP() << "cross build: no virtual MCU to exec";
    char name[128] = {};
    int slave = -1;
    ASSERT_EQ(openpty(&master_, &slave, name, nullptr, nullptr), 0);
    termios t{};
    tcgetattr(slave, &t);
    cfmakeraw(&t);
    tcsetattr(slave, TCSANOW, &t);
    tcgetattr(master_, &t);
    cfmakeraw(&t);
    tcsetattr(master_, TCSANOW, &t);
    fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
    pid_ = fork();
    ASSERT_GE(pid_, 0);
    if (pid_ == 0) {
      ::close(master_);
      execl(GE_VIRTUAL_MCU_PATH, GE_VIRTUAL_MCU_PATH, "--tty", name, "--seconds", "300",
            static_cast<char*>(nullptr));
      _exit(127);
    }
    ::close(slave);
  }
  void TearDown() override {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int status = 0;
      waitpid(pid_, &status, 0);
    }
    if (master_ >= 0) ::close(master_);
  }
  // A loaded machine can stall the program for longer than the 250 ms silence after which
  // the link calls it gone (then enable() is refused, kDisconnected); staleness is not what
  // this test is about (the lockstep tests and McuLink's own tests check it).
  static McuLinkConfig link_config() {
    McuLinkConfig c;
    c.stale_after_ns = kWait;
    return c;
  }
  static constexpr core::Nanos kWait = 20 * core::kNanosPerSecond;
  // Services the link every 5 ms until done() or kWait; true when done() held.
  template <typename Done>
  bool service_until(McuLink& link, Done&& done, bool heartbeats = true) {
    const core::Nanos deadline = clock_.now_ns() + kWait;
    while (clock_.now_ns() < deadline) {
      if (heartbeats) link.service();
      if (done()) return true;
      timespec nap{0, 5'000'000};
      nanosleep(&nap, nullptr);
    }
    return false;
  }
  int master_ = -1;
  pid_t pid_ = -1;
  core::MonotonicClock clock_;
};

TEST_F(VirtualMcuTest, TheProgramAgreesVersionReportsCountsCorruptionAndTripsItsFailsafe) {
  PtySerialPort port(master_);
  McuLink link(port, clock_, link_config());
  ASSERT_TRUE(link.connect(kWait).ok());
  std::array<RangeReading, 4> r{};
  ASSERT_TRUE(service_until(link, [&] {
    return link.ranges().read(r).ok() && r[0].status == RangeStatus::kValid &&
           r[2].status == RangeStatus::kNoEcho;
  }));
  EXPECT_NEAR(r[0].range_mm, 500, 3);
  ASSERT_TRUE(service_until(link, [&] { return link.imu().read().ok(); }));
  EXPECT_NEAR(link.imu().read()->pitch_mrad, 50, 5);

  const int errors_before = link.mcu_status()->cobs_errors + link.mcu_status()->crc_errors +
                            link.mcu_status()->bad_length;
  const std::array<std::uint8_t, 12> junk{0x00, 0x05, 0x01, 0x10, 0xAA, 0x00,
                                          0x03, 0x77, 0x66, 0x55, 0x44, 0x00};
  ASSERT_TRUE(port.write(junk).ok());
  EXPECT_TRUE(service_until(link, [&] {
    const auto& s = *link.mcu_status();
    return s.cobs_errors + s.crc_errors + s.bad_length >= errors_before + 2;
  }));

  // Enabled, then heartbeats stop: however slowly either process runs, the node's own
  // clock passes 100 ms without one and its failsafe counts a time-out (reported in Status
  // at 2 Hz) and disarms. A trip from a scheduling stall after the snapshot counts the same.
  const std::uint16_t timeouts_before = link.mcu_status()->heartbeat_timeouts;
  ASSERT_TRUE(link.motors().enable().ok());
  (void)link.motors().set_velocity({100, 100});
  const core::Nanos silent_until = clock_.now_ns() + 200 * core::kNanosPerMilli;
  ASSERT_TRUE(service_until(
      link, [&] { return clock_.now_ns() >= silent_until; }, false));
  EXPECT_TRUE(service_until(link, [&] {
    return link.mcu_status()->heartbeat_timeouts >= timeouts_before + 1 &&
           link.mcu_status()->failsafe ==
               static_cast<std::uint8_t>(proto::FailsafeState::kDisarmed);
  }));
}

}  // namespace
}  // namespace ge::hal::mcu
