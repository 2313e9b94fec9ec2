#include "host/core/latest_value.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

namespace ge::core {
namespace {

struct Pose {
  std::int64_t x_mm;
  std::int64_t y_mm;
  std::int32_t yaw_mrad;
  std::int32_t check;  // x + y + yaw, to detect torn reads
};

TEST(LatestValue, ReadBeforeAnyPublishReturnsFalse) {
  LatestValue<Pose> ch;
  LatestValue<Pose>::Read r{};
  std::uint64_t cursor = 0;
  EXPECT_FALSE(ch.read(r, cursor));
  EXPECT_EQ(ch.generation(), 0u);
}

TEST(LatestValue, ReadGivesTheNewestValue) {
  LatestValue<Pose> ch;
  ch.publish({1, 2, 3, 6});
  ch.publish({4, 5, 6, 15});
  LatestValue<Pose>::Read r{};
  std::uint64_t cursor = 0;
  ASSERT_TRUE(ch.read(r, cursor));
  EXPECT_EQ(r.value.x_mm, 4);
  EXPECT_EQ(r.value.yaw_mrad, 6);
  EXPECT_EQ(r.generation, 2u);
}

TEST(LatestValue, ReaderLearnsHowManyUpdatesItMissed) {
  LatestValue<int> ch;
  LatestValue<int>::Read r{};
  std::uint64_t cursor = 0;
  ch.publish(1);
  ASSERT_TRUE(ch.read(r, cursor));
  EXPECT_EQ(r.missed, 0u);
  ch.publish(2);
  ch.publish(3);
  ch.publish(4);
  ASSERT_TRUE(ch.read(r, cursor));
  EXPECT_EQ(r.value, 4);
  EXPECT_EQ(r.missed, 2u);  // 2 and 3 were never seen
  ASSERT_TRUE(ch.read(r, cursor));
  EXPECT_EQ(r.missed, 0u);  // re-reading the same value misses nothing
  EXPECT_EQ(r.generation, 3u + 1u);
}

TEST(LatestValue, FirstReadCountsEverythingPublishedBefore) {
  LatestValue<int> ch;
  ch.publish(1);
  ch.publish(2);
  LatestValue<int>::Read r{};
  std::uint64_t cursor = 0;
  ASSERT_TRUE(ch.read(r, cursor));
  EXPECT_EQ(r.missed, 1u);
}

// A large payload (like a small grid) written as fast as possible while two readers read:
// no reader ever sees a mix of two publishes. Run under ThreadSanitizer by scripts/test.
TEST(LatestValue, ConcurrentReadersNeverSeeATornValue) {
  struct Big {
    std::array<std::uint32_t, 256> cells;
  };
  LatestValue<Big> ch;
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> torn{0};
  std::atomic<std::uint64_t> reads{0};
  auto reader = [&] {
    std::uint64_t cursor = 0;
    std::uint64_t last_gen = 0;
    LatestValue<Big>::Read r{};
    while (!stop.load(std::memory_order_relaxed)) {
      if (!ch.read(r, cursor)) continue;
      const std::uint32_t first = r.value.cells[0];
      for (std::uint32_t c : r.value.cells) {
        if (c != first) {
          torn.fetch_add(1);
          break;
        }
      }
      if (r.generation < last_gen) torn.fetch_add(1);  // generations never go back
      last_gen = r.generation;
      reads.fetch_add(1, std::memory_order_relaxed);
    }
  };
  std::thread r1(reader);
  std::thread r2(reader);
  Big b{};
  for (std::uint32_t i = 1; i <= 20'000; ++i) {
    b.cells.fill(i);
    ch.publish(b);
  }
  // Let the readers take a few reads of the final value too.
  while (reads.load() < 100) std::this_thread::yield();
  stop = true;
  r1.join();
  r2.join();
  EXPECT_EQ(torn.load(), 0u);
  EXPECT_EQ(ch.generation(), 20'000u);
}

}  // namespace
}  // namespace ge::core
