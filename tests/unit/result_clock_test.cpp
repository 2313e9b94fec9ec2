#include <gtest/gtest.h>

#include <string>

#include "host/core/clock.hpp"
#include "host/core/result.hpp"

namespace ge::core {
namespace {

Result<int> parse_digit(char c) {
  if (c < '0' || c > '9') return make_error(ErrorCode::kBadData, "not a digit");
  return c - '0';
}

TEST(Result, CarriesAValue) {
  const Result<int> r = parse_digit('7');
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value(), 7);
}

TEST(Result, CarriesAnErrorWithMessage) {
  const Result<int> r = parse_digit('x');
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kBadData);
  EXPECT_STREQ(r.error().message, "not a digit");
  EXPECT_EQ(r.value_or(-1), -1);
}

TEST(Result, HoldsNonTrivialTypesAndCopies) {
  Result<std::string> a = std::string("camera");
  Result<std::string> b = a;
  Result<std::string> c = make_error(ErrorCode::kTimeout, "late");
  c = b;
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(*c, "camera");
  c = make_error(ErrorCode::kTimeout, "late");
  EXPECT_FALSE(c.ok());
}

TEST(Status, DefaultIsOk) {
  EXPECT_TRUE(Status{}.ok());
  const Status s = make_error(ErrorCode::kDisconnected, "gone", 19);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.error().os_errno, 19);
  EXPECT_STREQ(to_string(s.error().code), "disconnected");
}

TEST(ManualClock, MovesOnlyWhenStepped) {
  ManualClock clock(100);
  EXPECT_EQ(clock.now_ns(), 100);
  EXPECT_EQ(clock.now_ns(), 100);
  clock.advance(kNanosPerMilli);
  EXPECT_EQ(clock.now_ns(), 100 + kNanosPerMilli);
  clock.set(5);
  EXPECT_EQ(clock.now_ns(), 5);
}

TEST(MonotonicClock, NeverGoesBack) {
  MonotonicClock clock;
  Nanos prev = clock.now_ns();
  for (int i = 0; i < 1000; ++i) {
    const Nanos t = clock.now_ns();
    EXPECT_GE(t, prev);
    prev = t;
  }
  EXPECT_GT(prev, 0);
}

}  // namespace
}  // namespace ge::core
