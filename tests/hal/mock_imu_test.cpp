// MockImu: the sample the test set, noise-free, stamped by the injected clock.
#include "hal/mock/mock_imu.hpp"

#include <gtest/gtest.h>

#include "tests/support/alloc_guard.hpp"
namespace ge::hal::mock {
namespace {

using core::ErrorCode;
using core::kNanosPerMilli;
using core::ManualClock;

ImuSample level_and_still() {
  ImuSample s;
  s.accel_mm_s2 = {0, 0, 9807};
  s.gyro_mrad_s = {1, -2, 3};
  s.pitch_mrad = 17;
  s.attitude_valid = true;
  return s;
}

class MockImuTest : public ::testing::Test {
 protected:
  ManualClock clock_{2 * core::kNanosPerSecond};
  MockImu imu_{clock_};
};

TEST_F(MockImuTest, ReadBeforeAnySampleWouldBlock) {
  EXPECT_EQ(imu_.read().error().code, ErrorCode::kWouldBlock);
}

TEST_F(MockImuTest, ReadReturnsTheSetSampleStampedWithTheClock) {
  ImuSample set = level_and_still();
  set.stamp_ns = 12345;  // ignored
  imu_.set_sample(set);
  const auto got = imu_.read();
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->accel_mm_s2, set.accel_mm_s2);
  EXPECT_EQ(got->gyro_mrad_s, set.gyro_mrad_s);
  EXPECT_EQ(got->pitch_mrad, 17);
  EXPECT_TRUE(got->attitude_valid);
  EXPECT_EQ(got->stamp_ns, clock_.now_ns());
}

TEST_F(MockImuTest, RepeatedReadsAreNoiseFree) {
  imu_.set_sample(level_and_still());
  const auto a = imu_.read();
  clock_.advance(10 * kNanosPerMilli);
  const auto b = imu_.read();
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->accel_mm_s2, b->accel_mm_s2);
  EXPECT_EQ(a->gyro_mrad_s, b->gyro_mrad_s);
  EXPECT_EQ(b->stamp_ns - a->stamp_ns, 10 * kNanosPerMilli);
}

TEST_F(MockImuTest, DroppedReadWouldBlock) {
  imu_.set_sample(level_and_still());
  ASSERT_TRUE(imu_.faults().drop().ok());
  EXPECT_EQ(imu_.read().error().code, ErrorCode::kWouldBlock);
  EXPECT_TRUE(imu_.read().ok());
}

TEST_F(MockImuTest, DelayedSampleStampLagsTheClock) {
  imu_.set_sample(level_and_still());
  ASSERT_TRUE(imu_.faults().delay(30 * kNanosPerMilli).ok());
  const auto got = imu_.read();
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->stamp_ns, clock_.now_ns() - 30 * kNanosPerMilli);
}

TEST_F(MockImuTest, StuckImuRepeatsTheLastSampleWithFreshStamps) {
  imu_.set_sample(level_and_still());
  ASSERT_TRUE(imu_.read().ok());
  ASSERT_TRUE(imu_.faults().stick().ok());
  ImuSample turning = level_and_still();
  turning.gyro_mrad_s = {0, 0, 500};
  imu_.set_sample(turning);
  clock_.advance(kNanosPerMilli);
  const auto got = imu_.read();
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->gyro_mrad_s, level_and_still().gyro_mrad_s);
  EXPECT_EQ(got->stamp_ns, clock_.now_ns());
}

TEST_F(MockImuTest, InjectedErrorIsReturnedForTheNextNCalls) {
  imu_.set_sample(level_and_still());
  ASSERT_TRUE(imu_.faults().fail(ErrorCode::kBadData, 1).ok());
  EXPECT_EQ(imu_.read().error().code, ErrorCode::kBadData);
  EXPECT_TRUE(imu_.read().ok());
}

TEST_F(MockImuTest, DisconnectedImuFailsEveryReadUntilReconnect) {
  imu_.set_sample(level_and_still());
  ASSERT_TRUE(imu_.faults().disconnect().ok());
  EXPECT_EQ(imu_.read().error().code, ErrorCode::kDisconnected);
  EXPECT_EQ(imu_.read().error().code, ErrorCode::kDisconnected);
  imu_.faults().reconnect();
  EXPECT_TRUE(imu_.read().ok());
}

TEST_F(MockImuTest, ReadMakesNoAllocation) {
  imu_.set_sample(level_and_still());
  ASSERT_TRUE(imu_.faults().stick(500).ok());
  test::expect_no_allocations(
      [&] {
        for (int i = 0; i < 1000; ++i) static_cast<void>(imu_.read());
      },
      "MockImu::read");
}

}  // namespace
}  // namespace ge::hal::mock
