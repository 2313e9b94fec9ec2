#include "host/core/frame_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <thread>
#include <vector>

#include "host/core/frame_mailbox.hpp"
#include "host/core/spsc_ring.hpp"
#include "tests/support/alloc_guard.hpp"

namespace ge::core {
namespace {

struct Rec {
  std::vector<int> buf;
  int tag = 0;
};

TEST(FramePool, BuildsEveryRecordWithTheFactory) {
  FramePool<Rec> pool(3, [](std::size_t i) {
    return Rec{std::vector<int>(8), static_cast<int>(i * 10)};
  });
  EXPECT_EQ(pool.capacity(), 3u);
  EXPECT_EQ(pool.free_approx(), 3u);
  std::set<int> tags;
  for (int k = 0; k < 3; ++k) {
    FrameHandle h = pool.acquire();
    ASSERT_TRUE(h.valid());
    EXPECT_EQ(pool[h].buf.size(), 8u);
    tags.insert(pool[h].tag);
  }
  EXPECT_EQ(tags, (std::set<int>{0, 10, 20}));
}

TEST(FramePool, ExhaustionGivesAnInvalidHandle) {
  FramePool<Rec> pool(2, [](std::size_t) { return Rec{}; });
  FrameHandle a = pool.acquire();
  FrameHandle b = pool.acquire();
  ASSERT_TRUE(a.valid());
  ASSERT_TRUE(b.valid());
  EXPECT_NE(a.index, b.index);
  EXPECT_FALSE(pool.acquire().valid());
  EXPECT_EQ(pool.free_approx(), 0u);
  pool.release(a);
  FrameHandle c = pool.acquire();
  ASSERT_TRUE(c.valid());
  EXPECT_EQ(c.index, a.index);
}

TEST(FramePool, AcquireAndReleaseDoNotAllocate) {
  FramePool<Rec> pool(4, [](std::size_t) { return Rec{std::vector<int>(64)}; });
  ge::test::expect_no_allocations(
      [&] {
        for (int i = 0; i < 1000; ++i) {
          FrameHandle a = pool.acquire();
          FrameHandle b = pool.acquire();
          pool[a].buf[0] = i;
          pool.release(b);
          pool.release(a);
        }
      },
      "FramePool acquire/release");
}

// Handles cycle through a ring from one thread to another, which releases them, while the
// first acquires: no record is ever handed out twice. ThreadSanitizer checks the ordering.
TEST(FramePool, ConcurrentAcquireReleaseNeverHandsOutARecordTwice) {
  FramePool<Rec> pool(8, [](std::size_t) { return Rec{std::vector<int>(1)}; });
  SpscRing<FrameHandle> ring(8);
  std::atomic<int> in_use[8] = {};
  std::atomic<bool> double_use{false};
  constexpr int kFrames = 200'000;
  std::thread consumer([&] {
    int seen = 0;
    while (seen < kFrames) {
      FrameHandle* h = ring.front();
      if (h == nullptr) {
        std::this_thread::yield();
        continue;
      }
      const FrameHandle f = *h;
      ring.pop();
      if (pool[f].buf[0] != seen) double_use = true;
      in_use[f.index].fetch_sub(1);
      pool.release(f);
      ++seen;
    }
  });
  for (int i = 0; i < kFrames;) {
    FrameHandle h = pool.acquire();
    if (!h.valid()) {
      std::this_thread::yield();
      continue;
    }
    if (in_use[h.index].fetch_add(1) != 0) double_use = true;
    pool[h].buf[0] = i;
    while (!ring.try_push(h)) std::this_thread::yield();
    ++i;
  }
  consumer.join();
  EXPECT_FALSE(double_use.load());
  EXPECT_EQ(pool.free_approx(), 8u);
}

TEST(FrameMailbox, TakeOnEmptyGivesInvalid) {
  FrameMailbox box;
  EXPECT_FALSE(box.take().valid());
}

TEST(FrameMailbox, FreshestFrameWinsAndTheDisplacedOneIsReturned) {
  FrameMailbox box;
  EXPECT_FALSE(box.publish(FrameHandle{1}).valid());
  const FrameHandle displaced = box.publish(FrameHandle{2});
  ASSERT_TRUE(displaced.valid());
  EXPECT_EQ(displaced.index, 1u);
  const FrameHandle got = box.take();
  EXPECT_EQ(got.index, 2u);
  EXPECT_FALSE(box.take().valid());
}

}  // namespace
}  // namespace ge::core
