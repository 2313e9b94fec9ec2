#include "host/core/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

namespace ge::core {
namespace {

TEST(SpscRing, StartsEmpty) {
  SpscRing<int> ring(4);
  EXPECT_EQ(ring.front(), nullptr);
  EXPECT_TRUE(ring.empty_approx());
  EXPECT_EQ(ring.capacity(), 4u);
}

TEST(SpscRing, AcceptsOnlyPowerOfTwoCapacities) {
  EXPECT_TRUE(SpscRing<int>::valid_capacity(2));
  EXPECT_TRUE(SpscRing<int>::valid_capacity(1024));
  EXPECT_FALSE(SpscRing<int>::valid_capacity(0));
  EXPECT_FALSE(SpscRing<int>::valid_capacity(1));
  EXPECT_FALSE(SpscRing<int>::valid_capacity(6));
}

TEST(SpscRing, DeliversInFifoOrder) {
  SpscRing<int> ring(4);
  ASSERT_TRUE(ring.try_push(1));
  ASSERT_TRUE(ring.try_push(2));
  ASSERT_TRUE(ring.try_push(3));
  for (int expected : {1, 2, 3}) {
    int* v = ring.front();
    ASSERT_NE(v, nullptr);
    EXPECT_EQ(*v, expected);
    ring.pop();
  }
  EXPECT_EQ(ring.front(), nullptr);
}

TEST(SpscRing, RefusesPushWhenFullAndKeepsContents) {
  SpscRing<int> ring(2);
  ASSERT_TRUE(ring.try_push(10));
  ASSERT_TRUE(ring.try_push(11));
  EXPECT_FALSE(ring.try_push(12));
  EXPECT_EQ(ring.size_approx(), 2u);
  EXPECT_EQ(*ring.front(), 10);
  ring.pop();
  EXPECT_TRUE(ring.try_push(12));
  EXPECT_EQ(*ring.front(), 11);
}

TEST(SpscRing, FrontIsInPlaceAndStableUntilPop) {
  SpscRing<int> ring(2);
  ASSERT_TRUE(ring.try_push(5));
  int* a = ring.front();
  *a = 6;  // the consumer may work on the slot in place
  EXPECT_EQ(ring.front(), a);
  EXPECT_EQ(*ring.front(), 6);
}

TEST(SpscRing, WrapsAroundManyTimes) {
  SpscRing<std::uint32_t> ring(4);
  std::uint32_t next_in = 0;
  std::uint32_t next_out = 0;
  for (int round = 0; round < 1000; ++round) {
    const int n = 1 + round % 4;  // fill 1..4 each round: indices cross the mask often
    for (int i = 0; i < n; ++i) ASSERT_TRUE(ring.try_push(next_in++));
    for (int i = 0; i < n; ++i) {
      ASSERT_NE(ring.front(), nullptr);
      ASSERT_EQ(*ring.front(), next_out++);
      ring.pop();
    }
  }
  EXPECT_EQ(ring.front(), nullptr);
}

// Two threads, a million items: every item arrives once, in order, and the checksums agree.
// Run under ThreadSanitizer by scripts/test (tsan preset).
TEST(SpscRing, ConcurrentProducerConsumerPreservesEveryItem) {
  constexpr std::uint64_t kItems = 1'000'000;
  SpscRing<std::uint64_t> ring(64);
  std::uint64_t produced_sum = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 1; i <= kItems; ++i) {
      const std::uint64_t v = i * 2654435761u;
      while (!ring.try_push(v)) std::this_thread::yield();
      produced_sum += v;
    }
  });
  std::uint64_t consumed_sum = 0;
  std::uint64_t count = 0;
  bool in_order = true;
  while (count < kItems) {
    std::uint64_t* v = ring.front();
    if (v == nullptr) {
      std::this_thread::yield();
      continue;
    }
    ++count;
    if (*v != count * 2654435761u) in_order = false;
    consumed_sum += *v;
    ring.pop();
  }
  producer.join();
  EXPECT_TRUE(in_order);
  EXPECT_EQ(consumed_sum, produced_sum);
  EXPECT_EQ(ring.front(), nullptr);
}

}  // namespace
}  // namespace ge::core
