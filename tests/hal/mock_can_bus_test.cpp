// MockCanBus: paired ends, fixed queues, filters on receive, bus state, and faults per
// direction.
#include "hal/mock/mock_can_bus.hpp"

#include <gtest/gtest.h>

#include <array>

#include "tests/support/alloc_guard.hpp"
namespace ge::hal::mock {
namespace {

using core::ErrorCode;
using core::kNanosPerMilli;
using core::ManualClock;

CanFrame frame(std::uint32_t id, std::uint8_t first_byte = 0, bool extended = false) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.dlc = 1;
  f.data[0] = first_byte;
  return f;
}

class MockCanBusTest : public ::testing::Test {
 protected:
  ManualClock clock_{3 * core::kNanosPerSecond};
  MockCanBusPair bus_ = MockCanBus::make_pair(clock_, 4);
  MockCanBus& host_ = bus_.a;
  MockCanBus& device_ = bus_.b;
};

TEST_F(MockCanBusTest, WhatOneEndSendsTheOtherReceives) {
  ASSERT_TRUE(host_.send(frame(0x123, 7)).ok());
  const auto got = device_.receive(0);
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->id, 0x123u);
  EXPECT_EQ(got->data[0], 7);
  ASSERT_TRUE(device_.send(frame(0x321)).ok());
  EXPECT_EQ(host_.receive(0)->id, 0x321u);
}

TEST_F(MockCanBusTest, SenderDoesNotHearItself) {
  ASSERT_TRUE(host_.send(frame(0x123)).ok());
  EXPECT_EQ(host_.receive(0).error().code, ErrorCode::kWouldBlock);
}

TEST(MockCanBusConnect, ConnectLinksTwoEndsBothWays) {
  ManualClock clock;
  MockCanBus a(clock), b(clock);
  a.connect(b);
  EXPECT_TRUE(a.connected() && b.connected());
  ASSERT_TRUE(b.send(frame(0x10)).ok());
  EXPECT_TRUE(a.receive(0).ok());
}

TEST(MockCanBusConnect, DestroyingAnEndUnlinksItsPeer) {
  ManualClock clock;
  MockCanBus a(clock);
  {
    MockCanBus b(clock);
    a.connect(b);
  }
  EXPECT_FALSE(a.connected());
  EXPECT_TRUE(a.send(frame(0x10)).ok());  // kept for take_sent(), as when never connected
}

TEST_F(MockCanBusTest, ReceiveWithNothingQueuedWouldBlock) {
  EXPECT_EQ(device_.receive(0).error().code, ErrorCode::kWouldBlock);
}

TEST_F(MockCanBusTest, ReceivedFrameIsStampedWhenItArrived) {
  ASSERT_TRUE(host_.send(frame(0x1)).ok());
  const core::Nanos sent_at = clock_.now_ns();
  clock_.advance(5 * kNanosPerMilli);
  EXPECT_EQ(device_.receive(0)->stamp_ns, sent_at);
}

TEST_F(MockCanBusTest, FramesArriveInTheOrderSent) {
  for (std::uint32_t id = 1; id <= 3; ++id) ASSERT_TRUE(host_.send(frame(id)).ok());
  for (std::uint32_t id = 1; id <= 3; ++id) EXPECT_EQ(device_.receive(0)->id, id);
}

TEST_F(MockCanBusTest, SendIntoAFullQueueIsExhausted) {
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(host_.send(frame(0x1)).ok());
  EXPECT_EQ(host_.send(frame(0x1)).error().code, ErrorCode::kExhausted);
  ASSERT_TRUE(device_.receive(0).ok());
  EXPECT_TRUE(host_.send(frame(0x1)).ok());
}

TEST(MockCanBusUnconnected, SentFramesAreKeptForTakeSent) {
  ManualClock clock;
  MockCanBus bus(clock, 2);
  ASSERT_TRUE(bus.send(frame(0x7)).ok());
  ASSERT_TRUE(bus.send(frame(0x8)).ok());
  EXPECT_EQ(bus.send(frame(0x9)).error().code, ErrorCode::kExhausted);
  EXPECT_EQ(bus.take_sent()->id, 0x7u);
  EXPECT_EQ(bus.take_sent()->id, 0x8u);
  EXPECT_EQ(bus.take_sent().error().code, ErrorCode::kWouldBlock);
  EXPECT_EQ(bus.sent_count(), 2u);
}

TEST_F(MockCanBusTest, InjectedFrameIsReceivedStampedNow) {
  CanFrame f = frame(0x55);
  f.stamp_ns = 1;
  ASSERT_TRUE(device_.inject(f).ok());
  const auto got = device_.receive(0);
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->id, 0x55u);
  EXPECT_EQ(got->stamp_ns, clock_.now_ns());
}

TEST_F(MockCanBusTest, InjectIntoAFullQueueIsExhausted) {
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(device_.inject(frame(0x1)).ok());
  EXPECT_EQ(device_.inject(frame(0x1)).error().code, ErrorCode::kExhausted);
}

TEST_F(MockCanBusTest, FiltersDiscardFramesThatMatchNone) {
  const std::array<CanFilter, 1> filters{CanFilter{0x100, 0x700, false}};
  ASSERT_TRUE(device_.set_filters(filters).ok());
  ASSERT_TRUE(host_.send(frame(0x201)).ok());
  ASSERT_TRUE(host_.send(frame(0x1AB)).ok());
  EXPECT_EQ(device_.receive(0)->id, 0x1ABu);
  EXPECT_EQ(device_.rx_pending(), 0u);
}

TEST_F(MockCanBusTest, FilterExtendedFlagMustAgree) {
  const std::array<CanFilter, 1> filters{CanFilter{0x100, 0x7FF, false}};
  ASSERT_TRUE(device_.set_filters(filters).ok());
  ASSERT_TRUE(host_.send(frame(0x100, 0, true)).ok());
  EXPECT_EQ(device_.receive(0).error().code, ErrorCode::kWouldBlock);
}

TEST_F(MockCanBusTest, EmptyFilterListReceivesEverything) {
  const std::array<CanFilter, 1> filters{CanFilter{0x100, 0x7FF, false}};
  ASSERT_TRUE(device_.set_filters(filters).ok());
  ASSERT_TRUE(device_.set_filters({}).ok());
  ASSERT_TRUE(host_.send(frame(0x42)).ok());
  EXPECT_TRUE(device_.receive(0).ok());
}

TEST_F(MockCanBusTest, MoreThanMaxFiltersIsInvalid) {
  const std::array<CanFilter, MockCanBus::kMaxFilters + 1> filters{};
  EXPECT_EQ(device_.set_filters(filters).error().code, ErrorCode::kInvalidArgument);
}

TEST_F(MockCanBusTest, DlcAboveEightIsInvalid) {
  CanFrame f = frame(0x1);
  f.dlc = 9;
  EXPECT_EQ(host_.send(f).error().code, ErrorCode::kInvalidArgument);
}

TEST_F(MockCanBusTest, IdBeyondItsWidthIsInvalid) {
  EXPECT_EQ(host_.send(frame(0x800)).error().code, ErrorCode::kInvalidArgument);
  EXPECT_TRUE(host_.send(frame(0x800, 0, true)).ok());
  EXPECT_EQ(host_.send(frame(0x20000000, 0, true)).error().code, ErrorCode::kInvalidArgument);
}

TEST_F(MockCanBusTest, BusOffMakesSendStopped) {
  host_.set_state(CanBusState::kBusOff);
  EXPECT_EQ(host_.state(), CanBusState::kBusOff);
  EXPECT_EQ(host_.send(frame(0x1)).error().code, ErrorCode::kStopped);
  host_.set_state(CanBusState::kActive);
  EXPECT_TRUE(host_.send(frame(0x1)).ok());
}

TEST_F(MockCanBusTest, DownMakesSendStopped) {
  host_.set_state(CanBusState::kDown);
  EXPECT_EQ(host_.send(frame(0x1)).error().code, ErrorCode::kStopped);
}

TEST_F(MockCanBusTest, ErrorPassiveStillSends) {
  host_.set_state(CanBusState::kPassive);
  EXPECT_TRUE(host_.send(frame(0x1)).ok());
}

TEST_F(MockCanBusTest, StateOfOneEndDoesNotReachThePeer) {
  host_.set_state(CanBusState::kBusOff);
  EXPECT_EQ(device_.state(), CanBusState::kActive);
  EXPECT_TRUE(device_.send(frame(0x1)).ok());
}

// --- receive faults -----------------------------------------------------------------------

TEST_F(MockCanBusTest, DroppedReceiveLosesTheFrame) {
  ASSERT_TRUE(host_.send(frame(0x1)).ok());
  ASSERT_TRUE(host_.send(frame(0x2)).ok());
  ASSERT_TRUE(device_.rx_faults().drop().ok());
  EXPECT_EQ(device_.receive(0).error().code, ErrorCode::kWouldBlock);
  EXPECT_EQ(device_.receive(0)->id, 0x2u);
}

TEST_F(MockCanBusTest, DelayedReceiveStampLagsTheArrival) {
  ASSERT_TRUE(host_.send(frame(0x1)).ok());
  ASSERT_TRUE(device_.rx_faults().delay(15 * kNanosPerMilli).ok());
  EXPECT_EQ(device_.receive(0)->stamp_ns, clock_.now_ns() - 15 * kNanosPerMilli);
}

TEST_F(MockCanBusTest, StuckReceiveRepeatsTheLastFrameAndLeavesTheQueue) {
  ASSERT_TRUE(host_.send(frame(0x1, 9)).ok());
  ASSERT_TRUE(device_.receive(0).ok());
  ASSERT_TRUE(host_.send(frame(0x2)).ok());
  ASSERT_TRUE(device_.rx_faults().stick().ok());
  clock_.advance(kNanosPerMilli);
  const auto again = device_.receive(0);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->id, 0x1u);
  EXPECT_EQ(again->data[0], 9);
  EXPECT_EQ(again->stamp_ns, clock_.now_ns());
  EXPECT_EQ(device_.rx_pending(), 1u);
  device_.rx_faults().unstick();
  EXPECT_EQ(device_.receive(0)->id, 0x2u);
}

TEST_F(MockCanBusTest, InjectedReceiveErrorIsReturnedForTheNextNCalls) {
  ASSERT_TRUE(host_.send(frame(0x1)).ok());
  ASSERT_TRUE(device_.rx_faults().fail(ErrorCode::kIo, 1).ok());
  EXPECT_EQ(device_.receive(0).error().code, ErrorCode::kIo);
  EXPECT_TRUE(device_.receive(0).ok());
}

TEST_F(MockCanBusTest, DisconnectedReceiveFailsUntilReconnect) {
  ASSERT_TRUE(host_.send(frame(0x1)).ok());
  ASSERT_TRUE(device_.rx_faults().disconnect().ok());
  EXPECT_EQ(device_.receive(0).error().code, ErrorCode::kDisconnected);
  device_.rx_faults().reconnect();
  EXPECT_TRUE(device_.receive(0).ok());
}

// --- send faults --------------------------------------------------------------------------

TEST_F(MockCanBusTest, DroppedSendReturnsOkButNeverArrives) {
  ASSERT_TRUE(host_.tx_faults().drop().ok());
  EXPECT_TRUE(host_.send(frame(0x1)).ok());
  EXPECT_EQ(device_.receive(0).error().code, ErrorCode::kWouldBlock);
  EXPECT_EQ(host_.sent_count(), 1u);
}

TEST_F(MockCanBusTest, InjectedSendErrorIsReturnedForTheNextNCalls) {
  ASSERT_TRUE(host_.tx_faults().fail(ErrorCode::kIo, 2).ok());
  EXPECT_EQ(host_.send(frame(0x1)).error().code, ErrorCode::kIo);
  EXPECT_EQ(host_.send(frame(0x1)).error().code, ErrorCode::kIo);
  EXPECT_TRUE(host_.send(frame(0x1)).ok());
  EXPECT_EQ(device_.rx_pending(), 1u);
}

TEST_F(MockCanBusTest, DisconnectedSendFailsUntilReconnect) {
  ASSERT_TRUE(host_.tx_faults().disconnect().ok());
  EXPECT_EQ(host_.send(frame(0x1)).error().code, ErrorCode::kDisconnected);
  host_.tx_faults().reconnect();
  EXPECT_TRUE(host_.send(frame(0x1)).ok());
}

TEST_F(MockCanBusTest, UnplugFailsBothDirectionsUntilReplug) {
  ASSERT_TRUE(device_.send(frame(0x1)).ok());
  host_.unplug();
  EXPECT_EQ(host_.send(frame(0x2)).error().code, ErrorCode::kDisconnected);
  EXPECT_EQ(host_.receive(0).error().code, ErrorCode::kDisconnected);
  host_.replug();
  EXPECT_TRUE(host_.send(frame(0x2)).ok());
  EXPECT_TRUE(host_.receive(0).ok());
}

TEST_F(MockCanBusTest, SendAndReceiveMakeNoAllocation) {
  const std::array<CanFilter, 1> filters{CanFilter{0x100, 0x700, false}};
  ASSERT_TRUE(device_.set_filters(filters).ok());
  test::expect_no_allocations(
      [&] {
        for (std::uint32_t i = 0; i < 1000; ++i) {
          static_cast<void>(host_.send(frame(0x100 + (i & 0x1FF))));
          static_cast<void>(device_.receive(0));
        }
      },
      "MockCanBus::send/receive");
}

}  // namespace
}  // namespace ge::hal::mock
