#include "host/core/stage_stats.hpp"

#include <bit>

namespace ge::core {

std::size_t LatencyHistogram::bucket_of(Nanos v) noexcept {
  if (v <= 0) return 0;
  const auto u = static_cast<std::uint64_t>(v);
  if (u < kSub) return static_cast<std::size_t>(u);
  int e = 63 - std::countl_zero(u);  // floor(log2 u) >= kSubBits
  if (e > kMaxExponent) return kBuckets - 1;
  const std::uint64_t sub = (u >> (e - kSubBits)) - kSub;  // 0..kSub-1
  return kSub + static_cast<std::size_t>(e - kSubBits) * kSub + static_cast<std::size_t>(sub);
}

Nanos LatencyHistogram::value_of(std::size_t b) noexcept {
  if (b < kSub) return static_cast<Nanos>(b);
  const std::size_t octave = (b - kSub) / kSub;
  const std::size_t sub = (b - kSub) % kSub;
  const int e = static_cast<int>(octave) + kSubBits;
  // 64-bit before shifting: size_t is 32 bits on armhf.
  const std::uint64_t lower = static_cast<std::uint64_t>(kSub + sub) << (e - kSubBits);
  const std::uint64_t width = std::uint64_t{1} << (e - kSubBits);
  return static_cast<Nanos>(lower + width / 2);
}

std::uint64_t LatencyHistogram::total() const noexcept {
  std::uint64_t n = 0;
  for (const auto& c : counts_) n += c.load(std::memory_order_relaxed);
  return n;
}

Nanos LatencyHistogram::quantile(double q) const noexcept {
  std::array<std::uint32_t, kBuckets> copy;
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < kBuckets; ++i) {
    copy[i] = counts_[i].load(std::memory_order_relaxed);
    n += copy[i];
  }
  if (n == 0) return 0;
  if (q < 0) q = 0;
  if (q > 1) q = 1;
  // Nearest-rank: the smallest value with at least ceil(q * n) samples at or below it.
  auto rank = static_cast<std::uint64_t>(q * static_cast<double>(n) + 0.999999);
  if (rank == 0) rank = 1;
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < kBuckets; ++i) {
    seen += copy[i];
    if (seen >= rank) return value_of(i);
  }
  return value_of(kBuckets - 1);
}

void LatencyHistogram::reset() noexcept {
  for (auto& c : counts_) c.store(0, std::memory_order_relaxed);
}

void StageStats::record_latency(Nanos ns) noexcept {
  histogram_.record(ns);
  const std::uint64_t n = frames_.fetch_add(1, std::memory_order_relaxed);
  // Only the stage's own thread records, so load-then-store cannot lose an update.
  if (n == 0 || ns < min_ns_.load(std::memory_order_relaxed)) {
    min_ns_.store(ns, std::memory_order_relaxed);
  }
  if (ns > max_ns_.load(std::memory_order_relaxed)) max_ns_.store(ns, std::memory_order_relaxed);
}

StageStatsSnapshot StageStats::snapshot() const noexcept {
  StageStatsSnapshot s;
  s.frames = frames_.load(std::memory_order_relaxed);
  s.drops = drops_.load(std::memory_order_relaxed);
  s.errors = errors_.load(std::memory_order_relaxed);
  s.min_ns = min_ns_.load(std::memory_order_relaxed);
  s.max_ns = max_ns_.load(std::memory_order_relaxed);
  s.median_ns = histogram_.quantile(0.5);
  s.p99_ns = histogram_.quantile(0.99);
  // Bucket midpoints may fall outside the exact extremes; keep the summary ordered.
  if (s.frames > 0) {
    if (s.median_ns < s.min_ns) s.median_ns = s.min_ns;
    if (s.median_ns > s.max_ns) s.median_ns = s.max_ns;
    if (s.p99_ns < s.median_ns) s.p99_ns = s.median_ns;
    if (s.p99_ns > s.max_ns) s.p99_ns = s.max_ns;
  }
  return s;
}

}  // namespace ge::core
