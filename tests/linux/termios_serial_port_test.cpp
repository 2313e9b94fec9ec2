// TermiosSerialPort and WitmotionImu over a pseudo-terminal.

#include "hal/linux/termios_serial_port.hpp"

#include <gtest/gtest.h>
#include <poll.h>
#include <unistd.h>

#include <vector>

#include "hal/linux/witmotion_imu.hpp"
#include "hal/mock/mock_serial_port.hpp"
#include "tests/linux/pty_pair.hpp"

namespace ge::hal::linux_hal {
namespace {

using core::ErrorCode;
// How long a read waits for bytes already written on the other end. The pty hands them over
// on a kernel worker, which a loaded machine (sanitizer and qemu-user tiers in parallel on
// two cores) can hold back for far more than the microseconds it takes when idle; the read
// returns as soon as they arrive, so only a real loss costs the whole wait.
constexpr core::Nanos kReadWait = 10 * core::kNanosPerSecond;

class SerialOverPty : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(dev_.ok());
    const core::Status s = port_.open();
    ASSERT_TRUE(s.ok()) << s.error().message;
  }
  SerialConfig config() {
    SerialConfig c;
    c.device = dev_.path();
    c.baud = 115200;
    return c;
  }
  test::PtyDevice dev_;
  core::ManualClock clock_{1};
  TermiosSerialPort port_{clock_, config()};
};

TEST_F(SerialOverPty, BytesPassUnchangedBothWaysInRawMode) {
  // Bytes a cooked tty would translate or swallow: CR, LF, ^C, ^D, XOFF, 0xFF.
  const std::vector<std::uint8_t> in{0x0D, 0x0A, 0x03, 0x04, 0x13, 0xFF, 0x00};
  ASSERT_TRUE(dev_.write(in));
  std::vector<std::uint8_t> got;
  std::array<std::uint8_t, 64> buf{};
  while (got.size() < in.size()) {
    core::Result<std::size_t> r = port_.read(buf, kReadWait);
    ASSERT_TRUE(r.ok()) << r.error().message;
    got.insert(got.end(), buf.begin(), buf.begin() + static_cast<long>(*r));
  }
  EXPECT_EQ(got, in);
  ASSERT_TRUE(port_.write(in).ok());
  // The bytes may cross in more than one piece: read until all have come or kReadWait passes.
  std::vector<std::uint8_t> back;
  const core::MonotonicClock wall;
  const core::Nanos deadline = wall.now_ns() + kReadWait;
  while (back.size() < in.size() && wall.now_ns() < deadline) {
    pollfd p{dev_.master(), POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const ssize_t n = ::read(dev_.master(), buf.data(), buf.size());
    if (n <= 0) break;
    back.insert(back.end(), buf.begin(), buf.begin() + n);
  }
  EXPECT_EQ(back, in);
}

TEST_F(SerialOverPty, ReadTimesOutWithWouldBlock) {
  std::array<std::uint8_t, 8> buf{};
  EXPECT_EQ(port_.read(buf, 10 * core::kNanosPerMilli).error().code, ErrorCode::kWouldBlock);
  EXPECT_EQ(port_.read(std::span<std::uint8_t>{}, 0).error().code, ErrorCode::kInvalidArgument);
}

TEST_F(SerialOverPty, AnUnpluggedDeviceIsDisconnectedAndReopenedAfterTheBackOff) {
  dev_.unplug();
  std::array<std::uint8_t, 8> buf{};
  EXPECT_EQ(port_.read(buf, kReadWait).error().code, ErrorCode::kDisconnected);
  EXPECT_EQ(port_.counters().disconnects, 1u);
  dev_.plug();
  EXPECT_EQ(port_.read(buf, 0).error().code, ErrorCode::kDisconnected);  // still backing off
  clock_.advance(core::kNanosPerSecond);
  EXPECT_EQ(port_.read(buf, 0).error().code, ErrorCode::kWouldBlock);  // reopened, no data
  EXPECT_EQ(port_.counters().reconnects, 1u);
  const std::array<std::uint8_t, 1> one{0x42};
  ASSERT_TRUE(dev_.write(one));
  core::Result<std::size_t> r = port_.read(buf, kReadWait);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(buf[0], 0x42);
}

TEST(TermiosSerialPort, ANonStandardBaudOrAMissingDeviceIsNamed) {
  const core::ManualClock clock;
  TermiosSerialPort bad_baud(clock, {.device = "/dev/null", .baud = 12345});
  EXPECT_EQ(bad_baud.open().error().code, ErrorCode::kInvalidArgument);
  TermiosSerialPort missing(clock, {.device = "/dev/ttyNOPE42"});
  const core::Status s = missing.open();
  EXPECT_EQ(s.error().code, ErrorCode::kDisconnected);
  EXPECT_EQ(s.error().os_errno, ENOENT);
}

std::vector<std::uint8_t> imu_burst(std::int16_t ax, std::int16_t yaw_raw) {
  namespace w = ge::hal::witmotion;
  std::vector<std::uint8_t> out;
  for (const w::Packet& p :
       {w::Packet{w::kTypeAccel, {ax, 0, 2048, 2500}}, w::Packet{w::kTypeGyro, {0, 0, 1638, 2500}},
        w::Packet{w::kTypeAngle, {0, 0, yaw_raw, 0}}}) {
    const auto b = w::encode(p);
    out.insert(out.end(), b.begin(), b.end());
  }
  return out;
}

TEST_F(SerialOverPty, WitmotionImuReadsFragmentedPacketsIntoOneSample) {
  WitmotionImu imu(port_, clock_);
  EXPECT_EQ(imu.read().error().code, ErrorCode::kWouldBlock);
  const auto bytes = imu_burst(1024, 8192);
  // Three writes, split inside packets.
  ASSERT_TRUE(dev_.write(std::span(bytes).first(5)));
  ASSERT_TRUE(dev_.write(std::span(bytes).subspan(5, 12)));
  EXPECT_EQ(imu.read().error().code, ErrorCode::kWouldBlock);  // accel only so far
  ASSERT_TRUE(dev_.write(std::span(bytes).subspan(17)));
  core::Result<ImuSample> s = ge::core::make_error(ErrorCode::kWouldBlock, "");
  // Retry until a wall-clock deadline: the pty hands bytes over on a kernel worker (kReadWait).
  const core::MonotonicClock wall;
  const core::Nanos deadline = wall.now_ns() + kReadWait;
  while (!s.ok() && wall.now_ns() < deadline) {
    usleep(1000);
    s = imu.read();
  }
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->accel_mm_s2[0], 4903);  // 0.5 g
  EXPECT_EQ(s->accel_mm_s2[2], 9807);  // 1 g up
  EXPECT_EQ(s->gyro_mrad_s[2], 1745);  // 100 deg/s
  EXPECT_EQ(s->yaw_mrad, 785);         // 45 deg
  EXPECT_TRUE(s->attitude_valid);
  EXPECT_EQ(imu.read().error().code, ErrorCode::kWouldBlock);  // nothing new
}

TEST(WitmotionImu, OnlyBadChecksumsIsBadDataAndCounted) {
  mock::MockSerialPortPair pair(4096);
  const core::ManualClock clock;
  WitmotionImu imu(pair.a, clock);
  auto bytes = imu_burst(0, 0);
  for (std::size_t i = 10; i < bytes.size(); i += 11) bytes[i] ^= 0x01;
  ASSERT_TRUE(pair.b.write(bytes).ok());
  const core::Result<ImuSample> s = imu.read();
  EXPECT_EQ(s.error().code, ErrorCode::kBadData);
  EXPECT_EQ(imu.counters().checksum_errors, 3u);
  // Good packets afterwards: a sample again.
  ASSERT_TRUE(pair.b.write(imu_burst(0, 0)).ok());
  EXPECT_TRUE(imu.read().ok());
}

TEST(WitmotionImu, ByteByByteDeliveryStillParses) {
  mock::MockSerialPortPair pair(4096);
  pair.a.set_max_read_chunk(1);
  const core::ManualClock clock;
  WitmotionImu imu(pair.a, clock);
  ASSERT_TRUE(pair.b.write(imu_burst(2048, 0)).ok());
  core::Result<ImuSample> s = imu.read();
  for (int i = 0; i < 5 && !s.ok(); ++i) s = imu.read();
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->accel_mm_s2[0], 9807);
}

TEST(WitmotionImu, ADisconnectedPortIsReported) {
  mock::MockSerialPortPair pair(4096);
  const core::ManualClock clock;
  WitmotionImu imu(pair.a, clock);
  pair.a.unplug();
  EXPECT_EQ(imu.read().error().code, ErrorCode::kDisconnected);
}

}  // namespace
}  // namespace ge::hal::linux_hal
