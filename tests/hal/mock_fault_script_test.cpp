// FaultScript: faults scheduled by call count, with fixed capacity.
#include <gtest/gtest.h>

#include <cstddef>

#include "hal/mock/fault_script.hpp"

namespace ge::hal::mock {
namespace {

using core::ErrorCode;

bool untouched(const FaultAction& a) {
  return !a.disconnected && a.error == ErrorCode::kOk && !a.drop && !a.stuck && a.lag_ns == 0;
}

TEST(FaultScript, WithNothingScheduledEveryCallIsUntouched) {
  FaultScript script;
  for (int i = 0; i < 10; ++i) EXPECT_TRUE(untouched(script.on_call()));
}

TEST(FaultScript, CountsEveryCall) {
  FaultScript script;
  for (int i = 0; i < 3; ++i) static_cast<void>(script.on_call());
  EXPECT_EQ(script.calls(), 3u);
}

TEST(FaultScript, DropHitsTheNextCountCalls) {
  FaultScript script;
  ASSERT_TRUE(script.drop(2).ok());
  EXPECT_TRUE(script.on_call().drop);
  EXPECT_TRUE(script.on_call().drop);
  EXPECT_FALSE(script.on_call().drop);
}

TEST(FaultScript, AfterLetsThatManyCallsPassFirst) {
  FaultScript script;
  ASSERT_TRUE(script.drop(1, 2).ok());
  EXPECT_FALSE(script.on_call().drop);
  EXPECT_FALSE(script.on_call().drop);
  EXPECT_TRUE(script.on_call().drop);
  EXPECT_FALSE(script.on_call().drop);
}

TEST(FaultScript, ScheduleIsRelativeToCallsAlreadyMade) {
  FaultScript script;
  for (int i = 0; i < 5; ++i) static_cast<void>(script.on_call());
  ASSERT_TRUE(script.drop(1, 1).ok());
  EXPECT_FALSE(script.on_call().drop);
  EXPECT_TRUE(script.on_call().drop);
}

TEST(FaultScript, DelayReportsItsLagForItsWindow) {
  FaultScript script;
  ASSERT_TRUE(script.delay(5'000'000, 2).ok());
  EXPECT_EQ(script.on_call().lag_ns, 5'000'000);
  EXPECT_EQ(script.on_call().lag_ns, 5'000'000);
  EXPECT_EQ(script.on_call().lag_ns, 0);
}

TEST(FaultScript, OverlappingDelaysReportTheLargestLag) {
  FaultScript script;
  ASSERT_TRUE(script.delay(100, 3).ok());
  ASSERT_TRUE(script.delay(700, 1, 1).ok());
  EXPECT_EQ(script.on_call().lag_ns, 100);
  EXPECT_EQ(script.on_call().lag_ns, 700);
  EXPECT_EQ(script.on_call().lag_ns, 100);
}

TEST(FaultScript, FailReturnsTheCodeForTheNextNCalls) {
  FaultScript script;
  ASSERT_TRUE(script.fail(ErrorCode::kTimeout, 3).ok());
  for (int i = 0; i < 3; ++i) EXPECT_EQ(script.on_call().error, ErrorCode::kTimeout);
  EXPECT_EQ(script.on_call().error, ErrorCode::kOk);
}

TEST(FaultScript, OverlappingFailuresReportTheEarliestScheduled) {
  FaultScript script;
  ASSERT_TRUE(script.fail(ErrorCode::kIo, 2, 1).ok());
  ASSERT_TRUE(script.fail(ErrorCode::kBadData, 3).ok());
  EXPECT_EQ(script.on_call().error, ErrorCode::kBadData);
  EXPECT_EQ(script.on_call().error, ErrorCode::kIo);
  EXPECT_EQ(script.on_call().error, ErrorCode::kIo);
  EXPECT_EQ(script.on_call().error, ErrorCode::kOk);
}

TEST(FaultScript, StickLatchesUntilUnstick) {
  FaultScript script;
  ASSERT_TRUE(script.stick().ok());
  EXPECT_TRUE(script.stuck());
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(script.on_call().stuck);
  script.unstick();
  EXPECT_FALSE(script.on_call().stuck);
}

TEST(FaultScript, ScheduledStickLatchesAtItsCall) {
  FaultScript script;
  ASSERT_TRUE(script.stick(2).ok());
  EXPECT_FALSE(script.on_call().stuck);
  EXPECT_FALSE(script.on_call().stuck);
  EXPECT_TRUE(script.on_call().stuck);
  EXPECT_TRUE(script.on_call().stuck);
}

TEST(FaultScript, DisconnectLatchesUntilReconnect) {
  FaultScript script;
  ASSERT_TRUE(script.disconnect().ok());
  EXPECT_TRUE(script.disconnected());
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(script.on_call().disconnected);
  script.reconnect();
  EXPECT_FALSE(script.on_call().disconnected);
}

TEST(FaultScript, ScheduledDisconnectLatchesAtItsCall) {
  FaultScript script;
  ASSERT_TRUE(script.disconnect(1).ok());
  EXPECT_FALSE(script.on_call().disconnected);
  EXPECT_TRUE(script.on_call().disconnected);
  EXPECT_TRUE(script.on_call().disconnected);
}

TEST(FaultScript, ReconnectKeepsAFutureDisconnectScheduled) {
  FaultScript script;
  ASSERT_TRUE(script.disconnect().ok());
  ASSERT_TRUE(script.disconnect(2).ok());
  script.reconnect();
  EXPECT_FALSE(script.on_call().disconnected);
  EXPECT_FALSE(script.on_call().disconnected);
  EXPECT_TRUE(script.on_call().disconnected);
}

TEST(FaultScript, ForeverWindowNeverEnds) {
  FaultScript script;
  ASSERT_TRUE(script.fail(ErrorCode::kIo, FaultScript::kForever).ok());
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(script.on_call().error, ErrorCode::kIo);
  EXPECT_EQ(script.pending(), 1u);
}

TEST(FaultScript, ClearCancelsPendingFaultsAndBothLatches) {
  FaultScript script;
  ASSERT_TRUE(script.drop(5).ok());
  ASSERT_TRUE(script.stick().ok());
  ASSERT_TRUE(script.disconnect().ok());
  script.clear();
  EXPECT_EQ(script.pending(), 0u);
  EXPECT_TRUE(untouched(script.on_call()));
}

TEST(FaultScript, FinishedFaultsFreeTheirSlot) {
  FaultScript script;
  ASSERT_TRUE(script.drop(1).ok());
  EXPECT_EQ(script.pending(), 1u);
  static_cast<void>(script.on_call());
  EXPECT_EQ(script.pending(), 0u);
}

TEST(FaultScript, SchedulingBeyondCapacityIsExhausted) {
  FaultScript script;
  for (std::size_t i = 0; i < FaultScript::kCapacity; ++i) ASSERT_TRUE(script.drop(1, i).ok());
  EXPECT_EQ(script.drop(1).error().code, ErrorCode::kExhausted);
}

TEST(FaultScript, ImmediateLatchesNeedNoSlot) {
  FaultScript script;
  for (std::size_t i = 0; i < FaultScript::kCapacity; ++i) ASSERT_TRUE(script.drop(1, i).ok());
  EXPECT_TRUE(script.stick().ok());
  EXPECT_TRUE(script.disconnect().ok());
}

TEST(FaultScript, ZeroCountIsInvalid) {
  FaultScript script;
  EXPECT_EQ(script.drop(0).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(script.delay(10, 0).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(script.fail(ErrorCode::kIo, 0).error().code, ErrorCode::kInvalidArgument);
}

TEST(FaultScript, NegativeLagIsInvalid) {
  FaultScript script;
  EXPECT_EQ(script.delay(-1).error().code, ErrorCode::kInvalidArgument);
}

TEST(FaultScript, FailWithOkIsInvalid) {
  FaultScript script;
  EXPECT_EQ(script.fail(ErrorCode::kOk).error().code, ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace ge::hal::mock
