// MockRangeSensorArray: scripted readings, stamped by the injected clock; faults per array.
#include "hal/mock/mock_range_sensor_array.hpp"

#include <gtest/gtest.h>

#include <array>

#include "tests/support/alloc_guard.hpp"
namespace ge::hal::mock {
namespace {

using core::ErrorCode;
using core::kNanosPerMilli;
using core::ManualClock;

class MockRangeSensorArrayTest : public ::testing::Test {
 protected:
  core::Status read() { return array_.read(out_); }

  ManualClock clock_{5 * core::kNanosPerSecond};
  MockRangeSensorArray array_{clock_, 3};
  std::array<RangeReading, 3> out_{};
};

TEST_F(MockRangeSensorArrayTest, CountIsAsConstructed) {
  EXPECT_EQ(array_.count(), 3u);
}

TEST_F(MockRangeSensorArrayTest, SensorsNeverSetReportNotYetWithNoStamp) {
  ASSERT_TRUE(read().ok());
  for (const auto& r : out_) {
    EXPECT_EQ(r.status, RangeStatus::kNotYet);
    EXPECT_EQ(r.range_mm, 0u);
    EXPECT_EQ(r.stamp_ns, 0);
  }
}

TEST_F(MockRangeSensorArrayTest, ReadReturnsTheSetRangesStampedWithTheClock) {
  ASSERT_TRUE(array_.set_range(0, 1200).ok());
  ASSERT_TRUE(array_.set_range(2, 0, RangeStatus::kNoEcho).ok());
  ASSERT_TRUE(read().ok());
  EXPECT_EQ(out_[0].range_mm, 1200u);
  EXPECT_EQ(out_[0].status, RangeStatus::kValid);
  EXPECT_EQ(out_[0].stamp_ns, clock_.now_ns());
  EXPECT_EQ(out_[2].status, RangeStatus::kNoEcho);
  EXPECT_EQ(out_[2].stamp_ns, clock_.now_ns());
}

TEST_F(MockRangeSensorArrayTest, ReadingsKeepTheirValueUntilSetAgain) {
  ASSERT_TRUE(array_.set_range(1, 800).ok());
  ASSERT_TRUE(read().ok());
  clock_.advance(50 * kNanosPerMilli);
  ASSERT_TRUE(read().ok());
  EXPECT_EQ(out_[1].range_mm, 800u);
  EXPECT_EQ(out_[1].stamp_ns, clock_.now_ns());
}

TEST_F(MockRangeSensorArrayTest, SetRangeBeyondCountIsInvalid) {
  EXPECT_EQ(array_.set_range(3, 100).error().code, ErrorCode::kInvalidArgument);
}

TEST_F(MockRangeSensorArrayTest, ReadIntoAShortSpanIsInvalid) {
  std::array<RangeReading, 2> small{};
  EXPECT_EQ(array_.read(small).error().code, ErrorCode::kInvalidArgument);
}

TEST_F(MockRangeSensorArrayTest, DroppedReadWouldBlock) {
  ASSERT_TRUE(array_.faults().drop().ok());
  EXPECT_EQ(read().error().code, ErrorCode::kWouldBlock);
  EXPECT_TRUE(read().ok());
}

TEST_F(MockRangeSensorArrayTest, DelayedReadStampsLagTheClock) {
  ASSERT_TRUE(array_.set_range(0, 500).ok());
  ASSERT_TRUE(array_.faults().delay(200 * kNanosPerMilli).ok());
  ASSERT_TRUE(read().ok());
  EXPECT_EQ(out_[0].stamp_ns, clock_.now_ns() - 200 * kNanosPerMilli);
  EXPECT_EQ(out_[0].range_mm, 500u);
}

TEST_F(MockRangeSensorArrayTest, StuckArrayRepeatsTheLastReadingsWithFreshStamps) {
  ASSERT_TRUE(array_.set_range(0, 500).ok());
  ASSERT_TRUE(read().ok());
  ASSERT_TRUE(array_.faults().stick().ok());
  ASSERT_TRUE(array_.set_range(0, 900).ok());
  clock_.advance(100 * kNanosPerMilli);
  ASSERT_TRUE(read().ok());
  EXPECT_EQ(out_[0].range_mm, 500u);
  EXPECT_EQ(out_[0].stamp_ns, clock_.now_ns());
}

TEST_F(MockRangeSensorArrayTest, UnstickDeliversTheCurrentReadings) {
  ASSERT_TRUE(read().ok());
  ASSERT_TRUE(array_.faults().stick().ok());
  ASSERT_TRUE(array_.set_range(0, 900).ok());
  array_.faults().unstick();
  ASSERT_TRUE(read().ok());
  EXPECT_EQ(out_[0].range_mm, 900u);
}

TEST_F(MockRangeSensorArrayTest, InjectedErrorIsReturnedForTheNextNCalls) {
  ASSERT_TRUE(array_.faults().fail(ErrorCode::kIo, 2).ok());
  EXPECT_EQ(read().error().code, ErrorCode::kIo);
  EXPECT_EQ(read().error().code, ErrorCode::kIo);
  EXPECT_TRUE(read().ok());
}

TEST_F(MockRangeSensorArrayTest, DisconnectedArrayFailsEveryReadUntilReconnect) {
  ASSERT_TRUE(array_.faults().disconnect(1).ok());
  EXPECT_TRUE(read().ok());
  EXPECT_EQ(read().error().code, ErrorCode::kDisconnected);
  EXPECT_EQ(read().error().code, ErrorCode::kDisconnected);
  array_.faults().reconnect();
  EXPECT_TRUE(read().ok());
}

TEST_F(MockRangeSensorArrayTest, ReadMakesNoAllocation) {
  ASSERT_TRUE(array_.set_range(0, 700).ok());
  ASSERT_TRUE(array_.faults().stick(500).ok());
  test::expect_no_allocations(
      [&] {
        for (int i = 0; i < 1000; ++i) static_cast<void>(read());
      },
      "MockRangeSensorArray::read");
}

}  // namespace
}  // namespace ge::hal::mock
