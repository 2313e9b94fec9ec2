#include "host/core/stage_stats.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/alloc_guard.hpp"

namespace ge::core {
namespace {

TEST(LatencyHistogram, BucketsAreExactBelow32ns) {
  for (Nanos v = 0; v < 32; ++v)
    EXPECT_EQ(LatencyHistogram::value_of(LatencyHistogram::bucket_of(v)), v);
}

TEST(LatencyHistogram, BucketValueIsWithinThreePercent) {
  for (Nanos v = 32; v < 10 * kNanosPerSecond; v = v * 5 / 4 + 7) {
    const Nanos back = LatencyHistogram::value_of(LatencyHistogram::bucket_of(v));
    EXPECT_LE(std::abs(static_cast<double>(back - v)) / static_cast<double>(v), 0.032) << v;
  }
}

TEST(LatencyHistogram, BucketsAreMonotonic) {
  std::size_t prev = 0;
  for (Nanos v = 1; v < kNanosPerSecond; v = v * 9 / 8 + 1) {
    const std::size_t b = LatencyHistogram::bucket_of(v);
    EXPECT_GE(b, prev);
    prev = b;
  }
  EXPECT_LT(LatencyHistogram::bucket_of(Nanos{1} << 50), LatencyHistogram::kBuckets);
}

TEST(LatencyHistogram, QuantilesOfAUniformSpread) {
  LatencyHistogram h;
  for (Nanos us = 1; us <= 1000; ++us) h.record(us * 1000);
  EXPECT_EQ(h.total(), 1000u);
  EXPECT_NEAR(static_cast<double>(h.quantile(0.5)), 500e3, 500e3 * 0.032);
  EXPECT_NEAR(static_cast<double>(h.quantile(0.99)), 990e3, 990e3 * 0.032);
  EXPECT_EQ(LatencyHistogram{}.quantile(0.5), 0);
}

TEST(StageStats, SnapshotReportsMinMedianP99Max) {
  StageStats s;
  for (int i = 0; i < 99; ++i) s.record_latency(10'000);
  s.record_latency(2'000'000);
  s.record_latency(5'000);
  s.add_drops(3);
  s.add_error();
  const StageStatsSnapshot snap = s.snapshot();
  EXPECT_EQ(snap.frames, 101u);
  EXPECT_EQ(snap.drops, 3u);
  EXPECT_EQ(snap.errors, 1u);
  EXPECT_EQ(snap.min_ns, 5'000);
  EXPECT_EQ(snap.max_ns, 2'000'000);
  EXPECT_NEAR(static_cast<double>(snap.median_ns), 10'000, 320);
  EXPECT_LE(snap.median_ns, snap.p99_ns);
  EXPECT_LE(snap.p99_ns, snap.max_ns);
}

TEST(StageStats, RecordingDoesNotAllocate) {
  StageStats s;
  ge::test::expect_no_allocations(
      [&] {
        for (Nanos i = 0; i < 10'000; ++i) {
          s.record_latency(i * 37);
          s.add_drops();
        }
      },
      "StageStats::record_latency");
}

}  // namespace
}  // namespace ge::core
