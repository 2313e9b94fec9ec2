// MockGpioLine: a recording output, or an input playing back scripted edges; and faults.
#include "hal/mock/mock_gpio_line.hpp"

#include <gtest/gtest.h>

#include "tests/support/alloc_guard.hpp"
namespace ge::hal::mock {
namespace {

using core::ErrorCode;

class MockGpioOutputTest : public ::testing::Test {
 protected:
  MockGpioLine line_{GpioDirection::kOutput};
};

class MockGpioInputTest : public ::testing::Test {
 protected:
  void push(Edge edge, core::Nanos stamp_ns) {
    ASSERT_TRUE(line_.push_edge({edge, stamp_ns}).ok());
  }
  MockGpioLine line_{GpioDirection::kInput, false, 4};
};

// --- output -------------------------------------------------------------------------------

TEST_F(MockGpioOutputTest, RecordsSetCountTransitionsAndLastValue) {
  ASSERT_TRUE(line_.set_value(true).ok());
  ASSERT_TRUE(line_.set_value(true).ok());
  ASSERT_TRUE(line_.set_value(false).ok());
  EXPECT_EQ(line_.set_count(), 3u);
  EXPECT_EQ(line_.transition_count(), 2u);
  EXPECT_FALSE(line_.last_value());
}

TEST_F(MockGpioOutputTest, GetValueReadsBackTheLastValueSet) {
  ASSERT_TRUE(line_.set_value(true).ok());
  EXPECT_TRUE(line_.get_value().value_or(false));
}

TEST_F(MockGpioOutputTest, ReadEdgeIsNotSupported) {
  EXPECT_EQ(line_.read_edge(0).error().code, ErrorCode::kNotSupported);
}

TEST_F(MockGpioOutputTest, PushEdgeIsNotSupported) {
  EXPECT_EQ(line_.push_edge({Edge::kRising, 1}).error().code, ErrorCode::kNotSupported);
}

TEST_F(MockGpioOutputTest, StuckLineAcceptsWritesButReadsBackTheFrozenLevel) {
  ASSERT_TRUE(line_.faults().stick().ok());
  ASSERT_TRUE(line_.set_value(true).ok());
  EXPECT_EQ(line_.set_count(), 1u);
  EXPECT_TRUE(line_.last_value());
  EXPECT_FALSE(line_.get_value().value_or(true));
  line_.faults().unstick();
  EXPECT_TRUE(line_.get_value().value_or(false));
}

TEST_F(MockGpioOutputTest, InjectedErrorFailsTheWriteAndRecordsNothing) {
  ASSERT_TRUE(line_.faults().fail(ErrorCode::kIo).ok());
  EXPECT_EQ(line_.set_value(true).error().code, ErrorCode::kIo);
  EXPECT_EQ(line_.set_count(), 0u);
}

TEST_F(MockGpioOutputTest, DisconnectedLineFailsEveryCallUntilReconnect) {
  ASSERT_TRUE(line_.faults().disconnect().ok());
  EXPECT_EQ(line_.set_value(true).error().code, ErrorCode::kDisconnected);
  EXPECT_EQ(line_.get_value().error().code, ErrorCode::kDisconnected);
  line_.faults().reconnect();
  EXPECT_TRUE(line_.set_value(true).ok());
}

// --- input --------------------------------------------------------------------------------

TEST_F(MockGpioInputTest, SetValueIsNotSupported) {
  EXPECT_EQ(line_.set_value(true).error().code, ErrorCode::kNotSupported);
}

TEST_F(MockGpioInputTest, ReadEdgeReturnsScriptedEdgesInOrder) {
  push(Edge::kRising, 1000);
  push(Edge::kFalling, 1580);
  const auto a = line_.read_edge(0);
  const auto b = line_.read_edge(0);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->edge, Edge::kRising);
  EXPECT_EQ(a->stamp_ns, 1000);
  EXPECT_EQ(b->edge, Edge::kFalling);
  EXPECT_EQ(b->stamp_ns, 1580);
}

TEST_F(MockGpioInputTest, ReadEdgeWithNoneQueuedWouldBlock) {
  EXPECT_EQ(line_.read_edge(0).error().code, ErrorCode::kWouldBlock);
}

TEST_F(MockGpioInputTest, PushIntoAFullQueueIsExhausted) {
  for (int i = 0; i < 4; ++i) push(Edge::kRising, i);
  EXPECT_EQ(line_.push_edge({Edge::kRising, 9}).error().code, ErrorCode::kExhausted);
}

TEST_F(MockGpioInputTest, LevelFollowsTheEdgesRead) {
  push(Edge::kRising, 10);
  EXPECT_FALSE(line_.get_value().value_or(true));
  ASSERT_TRUE(line_.read_edge(0).ok());
  EXPECT_TRUE(line_.get_value().value_or(false));
}

TEST_F(MockGpioInputTest, SetLevelSetsTheLevelWithoutAnEdge) {
  line_.set_level(true);
  EXPECT_TRUE(line_.get_value().value_or(false));
  EXPECT_EQ(line_.edges_pending(), 0u);
}

TEST_F(MockGpioInputTest, DroppedEdgeIsLostButTheLevelStillMoves) {
  push(Edge::kRising, 10);
  push(Edge::kFalling, 20);
  ASSERT_TRUE(line_.faults().drop().ok());
  EXPECT_EQ(line_.read_edge(0).error().code, ErrorCode::kWouldBlock);
  EXPECT_TRUE(line_.get_value().value_or(false));
  EXPECT_EQ(line_.read_edge(0)->edge, Edge::kFalling);
}

TEST_F(MockGpioInputTest, DelayedEdgeStampLagsItsScriptedTime) {
  push(Edge::kRising, 5000);
  ASSERT_TRUE(line_.faults().delay(300).ok());
  EXPECT_EQ(line_.read_edge(0)->stamp_ns, 4700);
}

TEST_F(MockGpioInputTest, StuckLineMakesNoEdgesAndHoldsItsLevel) {
  line_.set_level(true);
  ASSERT_TRUE(line_.faults().stick().ok());
  push(Edge::kFalling, 10);
  EXPECT_EQ(line_.read_edge(0).error().code, ErrorCode::kWouldBlock);
  EXPECT_EQ(line_.edges_pending(), 0u);
  line_.set_level(false);
  EXPECT_TRUE(line_.get_value().value_or(false));
}

TEST_F(MockGpioInputTest, InjectedErrorIsReturnedForTheNextNCalls) {
  push(Edge::kRising, 10);
  ASSERT_TRUE(line_.faults().fail(ErrorCode::kIo, 1).ok());
  EXPECT_EQ(line_.read_edge(0).error().code, ErrorCode::kIo);
  EXPECT_TRUE(line_.read_edge(0).ok());
}

TEST_F(MockGpioInputTest, DisconnectedLineFailsUntilReconnectAndKeepsItsEdges) {
  push(Edge::kRising, 10);
  ASSERT_TRUE(line_.faults().disconnect().ok());
  EXPECT_EQ(line_.read_edge(0).error().code, ErrorCode::kDisconnected);
  line_.faults().reconnect();
  EXPECT_TRUE(line_.read_edge(0).ok());
}

TEST_F(MockGpioInputTest, ReadEdgeMakesNoAllocation) {
  test::expect_no_allocations(
      [&] {
        for (core::Nanos t = 0; t < 1000; ++t) {
          static_cast<void>(line_.push_edge({t % 2 == 0 ? Edge::kRising : Edge::kFalling, t}));
          static_cast<void>(line_.read_edge(0));
          static_cast<void>(line_.get_value());
        }
      },
      "MockGpioLine::read_edge/get_value");
}

}  // namespace
}  // namespace ge::hal::mock
