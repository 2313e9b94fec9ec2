// MockSerialPort: paired byte pipes with fixed rings, injected bytes, and faults per
// direction.
#include "hal/mock/mock_serial_port.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "tests/support/alloc_guard.hpp"
namespace ge::hal::mock {
namespace {

using core::ErrorCode;

class MockSerialPortTest : public ::testing::Test {
 protected:
  // Reads what is there into a vector; empty on any error.
  std::vector<std::uint8_t> read_all(MockSerialPort& port) {
    std::array<std::uint8_t, 64> buf{};
    const auto n = port.read(buf, 0);
    if (!n.ok()) return {};
    return {buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(*n)};
  }

  MockSerialPortPair link_ = MockSerialPort::make_pair(16);
  MockSerialPort& host_ = link_.a;
  MockSerialPort& device_ = link_.b;
  const std::vector<std::uint8_t> hello_{'h', 'e', 'l', 'l', 'o'};
};

TEST_F(MockSerialPortTest, WhatOneEndWritesTheOtherReads) {
  ASSERT_TRUE(host_.write(hello_).ok());
  EXPECT_EQ(read_all(device_), hello_);
  ASSERT_TRUE(device_.write(hello_).ok());
  EXPECT_EQ(read_all(host_), hello_);
}

TEST(MockSerialPortConnect, ConnectLinksTwoEndsBothWays) {
  MockSerialPort a(8), b(8);
  a.connect(b);
  const std::array<std::uint8_t, 1> byte{0x5A};
  ASSERT_TRUE(b.write(byte).ok());
  EXPECT_EQ(a.available(), 1u);
}

TEST_F(MockSerialPortTest, ReadWithNothingThereWouldBlock) {
  std::array<std::uint8_t, 4> buf{};
  EXPECT_EQ(device_.read(buf, 0).error().code, ErrorCode::kWouldBlock);
}

TEST_F(MockSerialPortTest, ReadIntoAnEmptyBufferIsInvalid) {
  ASSERT_TRUE(host_.write(hello_).ok());
  EXPECT_EQ(device_.read({}, 0).error().code, ErrorCode::kInvalidArgument);
}

TEST_F(MockSerialPortTest, ReadReturnsAtMostTheBufferSize) {
  ASSERT_TRUE(host_.write(hello_).ok());
  std::array<std::uint8_t, 2> buf{};
  ASSERT_EQ(device_.read(buf, 0).value_or(0), 2u);
  EXPECT_EQ(buf[0], 'h');
  EXPECT_EQ(device_.available(), 3u);
}

TEST_F(MockSerialPortTest, MaxReadChunkFragmentsTheInput) {
  device_.set_max_read_chunk(2);
  ASSERT_TRUE(host_.write(hello_).ok());
  EXPECT_EQ(read_all(device_).size(), 2u);
  EXPECT_EQ(read_all(device_).size(), 2u);
  EXPECT_EQ(read_all(device_).size(), 1u);
}

TEST_F(MockSerialPortTest, WriteThatDoesNotFitTimesOutAndWritesNothing) {
  const std::vector<std::uint8_t> big(17, 0x11);
  EXPECT_EQ(host_.write(big).error().code, ErrorCode::kTimeout);
  EXPECT_EQ(device_.available(), 0u);
}

TEST(MockSerialPortUnconnected, WrittenBytesAreKeptForTakeWritten) {
  MockSerialPort port(8);
  const std::array<std::uint8_t, 3> req{1, 2, 3};
  ASSERT_TRUE(port.write(req).ok());
  std::array<std::uint8_t, 8> out{};
  ASSERT_EQ(port.take_written(out), 3u);
  EXPECT_EQ(out[2], 3);
  EXPECT_EQ(port.take_written(out), 0u);
}

TEST_F(MockSerialPortTest, InjectedBytesAreRead) {
  ASSERT_TRUE(device_.inject(hello_).ok());
  EXPECT_EQ(read_all(device_), hello_);
}

TEST_F(MockSerialPortTest, InjectThatDoesNotFitIsExhaustedAndQueuesNothing) {
  const std::vector<std::uint8_t> big(17, 0x11);
  EXPECT_EQ(device_.inject(big).error().code, ErrorCode::kExhausted);
  EXPECT_EQ(device_.available(), 0u);
}

TEST_F(MockSerialPortTest, GarbageRepeatsForTheSameSeed) {
  MockSerialPort other(16);
  ASSERT_TRUE(device_.inject_garbage(10, 42).ok());
  ASSERT_TRUE(other.inject_garbage(10, 42).ok());
  const auto a = read_all(device_);
  EXPECT_EQ(a.size(), 10u);
  EXPECT_EQ(a, read_all(other));
}

TEST_F(MockSerialPortTest, GarbageDiffersBetweenSeeds) {
  MockSerialPort other(16);
  ASSERT_TRUE(device_.inject_garbage(10, 1).ok());
  ASSERT_TRUE(other.inject_garbage(10, 2).ok());
  EXPECT_NE(read_all(device_), read_all(other));
}

TEST_F(MockSerialPortTest, FlushInputDiscardsUnreadBytes) {
  ASSERT_TRUE(host_.write(hello_).ok());
  device_.flush_input();
  EXPECT_EQ(device_.available(), 0u);
}

// --- read faults --------------------------------------------------------------------------

TEST_F(MockSerialPortTest, DroppedReadLosesTheBytesItWouldHaveReturned) {
  device_.set_max_read_chunk(3);
  ASSERT_TRUE(host_.write(hello_).ok());
  ASSERT_TRUE(device_.rx_faults().drop().ok());
  std::array<std::uint8_t, 8> buf{};
  EXPECT_EQ(device_.read(buf, 0).error().code, ErrorCode::kWouldBlock);
  EXPECT_EQ(read_all(device_), (std::vector<std::uint8_t>{'l', 'o'}));
}

TEST_F(MockSerialPortTest, DelayAndStuckLeaveTheByteStreamAlone) {
  ASSERT_TRUE(device_.rx_faults().delay(1000).ok());
  ASSERT_TRUE(device_.rx_faults().stick().ok());
  ASSERT_TRUE(host_.write(hello_).ok());
  EXPECT_EQ(read_all(device_), hello_);
}

TEST_F(MockSerialPortTest, InjectedReadErrorIsReturnedForTheNextNCalls) {
  ASSERT_TRUE(host_.write(hello_).ok());
  ASSERT_TRUE(device_.rx_faults().fail(ErrorCode::kIo, 1).ok());
  std::array<std::uint8_t, 8> buf{};
  EXPECT_EQ(device_.read(buf, 0).error().code, ErrorCode::kIo);
  EXPECT_EQ(read_all(device_), hello_);
}

TEST_F(MockSerialPortTest, DisconnectedReadFailsUntilReconnect) {
  ASSERT_TRUE(host_.write(hello_).ok());
  ASSERT_TRUE(device_.rx_faults().disconnect().ok());
  std::array<std::uint8_t, 8> buf{};
  EXPECT_EQ(device_.read(buf, 0).error().code, ErrorCode::kDisconnected);
  device_.rx_faults().reconnect();
  EXPECT_EQ(read_all(device_), hello_);
}

// --- write faults -------------------------------------------------------------------------

TEST_F(MockSerialPortTest, DroppedWriteReturnsOkButNeverArrives) {
  ASSERT_TRUE(host_.tx_faults().drop().ok());
  EXPECT_TRUE(host_.write(hello_).ok());
  EXPECT_EQ(device_.available(), 0u);
}

TEST_F(MockSerialPortTest, InjectedWriteErrorIsReturnedForTheNextNCalls) {
  ASSERT_TRUE(host_.tx_faults().fail(ErrorCode::kTimeout, 1).ok());
  EXPECT_EQ(host_.write(hello_).error().code, ErrorCode::kTimeout);
  EXPECT_TRUE(host_.write(hello_).ok());
}

TEST_F(MockSerialPortTest, UnplugFailsBothDirectionsUntilReplug) {
  ASSERT_TRUE(device_.write(hello_).ok());
  host_.unplug();
  std::array<std::uint8_t, 8> buf{};
  EXPECT_EQ(host_.write(hello_).error().code, ErrorCode::kDisconnected);
  EXPECT_EQ(host_.read(buf, 0).error().code, ErrorCode::kDisconnected);
  host_.replug();
  EXPECT_TRUE(host_.write(hello_).ok());
  EXPECT_EQ(read_all(host_), hello_);
}

TEST_F(MockSerialPortTest, WriteAndReadMakeNoAllocation) {
  const std::array<std::uint8_t, 5> msg{1, 2, 3, 4, 5};
  std::array<std::uint8_t, 8> buf{};
  test::expect_no_allocations(
      [&] {
        for (int i = 0; i < 1000; ++i) {
          static_cast<void>(host_.write(msg));
          static_cast<void>(device_.read(buf, 0));
        }
      },
      "MockSerialPort::write/read");
}

}  // namespace
}  // namespace ge::hal::mock
