// SocketCanBus over a socketpair carrying struct can_frame (the hal tier), and over a real
// vcan0 when the machine has one (the kernel tier runs this inside its VM).

#include "hal/linux/socketcan_bus.hpp"

#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <sys/socket.h>

#include <cstring>

#include "host/core/clock.hpp"
#include "tests/linux/can_socketpair.hpp"
#include "tests/linux/device_tests.hpp"

namespace ge::hal::linux_hal {
namespace {

using core::ErrorCode;
constexpr core::Nanos kWait = 200 * core::kNanosPerMilli;

CanFrame data_frame(std::uint32_t id, std::uint8_t dlc, bool extended = false) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.dlc = dlc;
  for (std::uint8_t i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(0x10 + i);
  return f;
}

// Writes a raw can_frame into one end, as the kernel would deliver an error frame.
void write_raw(int fd, std::uint32_t can_id, std::array<std::uint8_t, 8> data = {}) {
  can_frame raw{};
  raw.can_id = can_id;
  raw.len = CAN_ERR_DLC;
  std::memcpy(raw.data, data.data(), 8);
  ASSERT_EQ(::send(fd, &raw, sizeof raw, 0), static_cast<ssize_t>(sizeof raw));
}

TEST(SocketCanBus, DeliversStandardExtendedAndRemoteFramesUnchanged) {
  test::CanSocketPair p;
  CanFrame ext = data_frame(0x1ABCDEF0, 8, true);
  CanFrame rtr = data_frame(0x123, 0);
  rtr.remote = true;
  for (const CanFrame& f : {data_frame(0x7FF, 3), ext, rtr}) {
    ASSERT_TRUE(p.a.send(f).ok());
    core::Result<CanFrame> r = p.b.receive(kWait);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->id, f.id);
    EXPECT_EQ(r->extended, f.extended);
    EXPECT_EQ(r->remote, f.remote);
    EXPECT_EQ(r->dlc, f.dlc);
    EXPECT_EQ(r->data, f.data);
  }
  EXPECT_EQ(p.a.counters().tx_frames, 3u);
  EXPECT_EQ(p.b.counters().rx_frames, 3u);
}

TEST(SocketCanBus, StampsWithTheKernelReceiveTimeOnTheMonotonicClock) {
  test::CanSocketPair p;
  const core::MonotonicClock clock;
  const core::Nanos before = clock.now_ns();
  ASSERT_TRUE(p.a.send(data_frame(0x10, 1)).ok());
  core::Result<CanFrame> r = p.b.receive(kWait);
  const core::Nanos after = clock.now_ns();
  ASSERT_TRUE(r.ok());
  // Realtime-to-monotonic conversion may be off by the clocks' read skew: allow 1 ms.
  EXPECT_GE(r->stamp_ns, before - core::kNanosPerMilli);
  EXPECT_LE(r->stamp_ns, after + core::kNanosPerMilli);
#if GE_TESTS_UNDER_QEMU_USER
  // qemu-user (the cross tiers) does not pass SO_TIMESTAMPNS control messages through; the
  // driver then stamps at receive time, which the range check above covers.
  if (!p.b.kernel_timestamps()) GTEST_SKIP() << "no timestamp control messages under qemu-user";
#endif
  EXPECT_TRUE(p.b.kernel_timestamps());
}

TEST(SocketCanBus, ReceiveTimesOutWithWouldBlock) {
  test::CanSocketPair p;
  const core::MonotonicClock clock;
  const core::Nanos t0 = clock.now_ns();
  core::Result<CanFrame> r = p.b.receive(20 * core::kNanosPerMilli);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kWouldBlock);
  EXPECT_GE(clock.now_ns() - t0, 19 * core::kNanosPerMilli);
  EXPECT_EQ(p.b.receive(0).error().code, ErrorCode::kWouldBlock);
}

TEST(SocketCanBus, RejectsBadDlcAndIdsWithoutSending) {
  test::CanSocketPair p;
  EXPECT_EQ(p.a.send(data_frame(0x10, 9)).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(p.a.send(data_frame(0x800, 1)).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(p.a.send(data_frame(0x20000000, 1, true)).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(p.b.receive(0).error().code, ErrorCode::kWouldBlock);
}

TEST(SocketCanBus, FiltersPassOnlyMatchingFramesAndRequireTheSameFrameFormat) {
  test::CanSocketPair p;
  const std::array<CanFilter, 1> filters{CanFilter{0x020, 0x7E0, false}};  // node 1, any cmd
  ASSERT_TRUE(p.b.set_filters(filters).ok());
  ASSERT_TRUE(p.a.send(data_frame(0x001, 1)).ok());        // node 0: filtered
  ASSERT_TRUE(p.a.send(data_frame(0x021, 1, true)).ok());  // extended: filtered
  ASSERT_TRUE(p.a.send(data_frame(0x029, 2)).ok());        // node 1: passes
  core::Result<CanFrame> r = p.b.receive(kWait);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->id, 0x029u);
  EXPECT_EQ(p.b.counters().filtered_out, 2u);
  ASSERT_TRUE(p.b.set_filters({}).ok());  // empty: everything again
  ASSERT_TRUE(p.a.send(data_frame(0x001, 1)).ok());
  EXPECT_TRUE(p.b.receive(kWait).ok());
}

TEST(SocketCanBus, ErrorFramesMoveTheStateAndAreNotDelivered) {
  test::CanSocketPair p;
  EXPECT_EQ(p.b.state(), CanBusState::kActive);
  write_raw(p.a.fd(), CAN_ERR_FLAG | CAN_ERR_CRTL, {0, CAN_ERR_CRTL_TX_WARNING});
  EXPECT_EQ(p.b.receive(20 * core::kNanosPerMilli).error().code, ErrorCode::kWouldBlock);
  EXPECT_EQ(p.b.state(), CanBusState::kWarning);
  write_raw(p.a.fd(), CAN_ERR_FLAG | CAN_ERR_CRTL, {0, CAN_ERR_CRTL_RX_PASSIVE});
  (void)p.b.receive(20 * core::kNanosPerMilli);
  EXPECT_EQ(p.b.state(), CanBusState::kPassive);
  EXPECT_EQ(p.b.counters().error_frames, 2u);
}

TEST(SocketCanBus, BusOffStopsSendingUntilTheControllerRestarts) {
  test::CanSocketPair p;
  write_raw(p.a.fd(), CAN_ERR_FLAG | CAN_ERR_BUSOFF);
  (void)p.b.receive(20 * core::kNanosPerMilli);
  EXPECT_EQ(p.b.state(), CanBusState::kBusOff);
  EXPECT_EQ(p.b.counters().bus_off_events, 1u);
  const core::Status s = p.b.send(data_frame(0x10, 1));
  EXPECT_EQ(s.error().code, ErrorCode::kStopped);
  EXPECT_NE(std::strstr(s.error().message, "bus-off"), nullptr);

  write_raw(p.a.fd(), CAN_ERR_FLAG | CAN_ERR_RESTARTED);
  (void)p.b.receive(20 * core::kNanosPerMilli);
  EXPECT_EQ(p.b.state(), CanBusState::kActive);
  EXPECT_EQ(p.b.counters().restarts, 1u);
  EXPECT_TRUE(p.b.send(data_frame(0x10, 1)).ok());
}

TEST(SocketCanBus, AFullTransmitQueueIsExhaustedNotAnErrorAndDrainsAgain) {
  test::CanSocketPair p;
  const int small = 1;  // the kernel rounds this up to its minimum
  ASSERT_EQ(::setsockopt(p.a.fd(), SOL_SOCKET, SO_SNDBUF, &small, sizeof small), 0);
  core::Status s;
  int sent = 0;
  for (; sent < 100000; ++sent) {
    s = p.a.send(data_frame(0x10, 8));
    if (!s.ok()) break;
  }
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kExhausted) << s.error().message;
  EXPECT_EQ(p.a.counters().tx_queue_full, 1u);
  while (p.b.receive(0).ok()) {
  }
  EXPECT_TRUE(p.a.send(data_frame(0x10, 8)).ok());
}

TEST(SocketCanBus, APeerThatClosesIsDisconnected) {
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
  SocketCanBus a{UniqueFd(sv[0])};
  { SocketCanBus b{UniqueFd(sv[1])}; }
  EXPECT_EQ(a.receive(kWait).error().code, ErrorCode::kDisconnected);
  EXPECT_EQ(a.send(data_frame(0x10, 1)).error().code, ErrorCode::kDisconnected);
}

TEST(SocketCanBus, OpeningAMissingInterfaceSaysWhatToCheck) {
  core::Result<SocketCanBus> r = SocketCanBus::open("nocan42");
  ASSERT_FALSE(r.ok());
  // kDisconnected (no such interface) or kIo (no CAN support in this kernel).
  EXPECT_TRUE(r.error().code == ErrorCode::kDisconnected || r.error().code == ErrorCode::kIo);
  EXPECT_EQ(SocketCanBus::open("a-name-longer-than-ifnamsiz").error().code,
            ErrorCode::kInvalidArgument);
}

// On a real vcan0 (the kernel tier's VM): two sockets on one interface see each other.
TEST(SocketCanBusOnVcan, TwoSocketsExchangeFramesWithKernelTimestamps) {
  if (!test::kOwnDevices) GTEST_SKIP() << test::kSharedDeviceSkip;
  if (::if_nametoindex("vcan0") == 0) GTEST_SKIP() << "no vcan0 here (the kernel tier has one)";
  core::Result<SocketCanBus> a = SocketCanBus::open("vcan0");
  core::Result<SocketCanBus> b = SocketCanBus::open("vcan0");
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(b.ok()) << b.error().message;
  const std::array<CanFilter, 1> filters{CanFilter{0x123, 0x7FF, false}};
  ASSERT_TRUE(b->set_filters(filters).ok());
  ASSERT_TRUE(a->send(data_frame(0x321, 1)).ok());
  ASSERT_TRUE(a->send(data_frame(0x123, 4)).ok());
  core::Result<CanFrame> r = b->receive(kWait);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->id, 0x123u);
  EXPECT_EQ(r->dlc, 4);
  EXPECT_TRUE(b->kernel_timestamps());
  EXPECT_EQ(b->counters().filtered_out, 0u);  // the kernel filtered 0x321 already
}

}  // namespace
}  // namespace ge::hal::linux_hal
