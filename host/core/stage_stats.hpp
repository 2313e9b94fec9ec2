#pragma once
// Per-stage statistics without allocation: frames, drops, errors and a latency histogram
// that yields min / median / p99 / max. The stage's own thread records; any thread may take
// a snapshot (counters are relaxed atomics: a snapshot is approximate while running and
// exact after the runner has stopped).

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "host/core/clock.hpp"

namespace ge::core {

// Log-linear buckets (as in HdrHistogram): exact below 32 ns, then 32 buckets per power of
// two, so a reported percentile is within about 3% of the true value, up to ~18 minutes.
class LatencyHistogram {
 public:
  static constexpr int kSubBits = 5;
  static constexpr std::size_t kSub = std::size_t{1} << kSubBits;
  static constexpr int kMaxExponent = 40;  // 2^40 ns
  static constexpr std::size_t kBuckets = kSub + (kMaxExponent - kSubBits + 1) * kSub;

  void record(Nanos v) noexcept { counts_[bucket_of(v)].fetch_add(1, std::memory_order_relaxed); }

  [[nodiscard]] static std::size_t bucket_of(Nanos v) noexcept;
  // Midpoint of bucket b (its lower bound below 32 ns, where buckets are exact).
  [[nodiscard]] static Nanos value_of(std::size_t b) noexcept;

  // Value at quantile q in [0, 1] over a copy of the counts; 0 when empty.
  [[nodiscard]] Nanos quantile(double q) const noexcept;
  [[nodiscard]] std::uint64_t total() const noexcept;
  void reset() noexcept;

 private:
  std::array<std::atomic<std::uint32_t>, kBuckets> counts_{};
};

struct StageStatsSnapshot {
  std::uint64_t frames = 0;  // units of work done
  std::uint64_t drops = 0;   // frames this stage discarded (overflow, stale, pool empty)
  std::uint64_t errors = 0;  // steps that ended in an error (device, bad data)
  Nanos min_ns = 0;
  Nanos median_ns = 0;
  Nanos p99_ns = 0;
  Nanos max_ns = 0;
};

class StageStats {
 public:
  void record_latency(Nanos ns) noexcept;
  void add_drops(std::uint64_t n = 1) noexcept { drops_.fetch_add(n, std::memory_order_relaxed); }
  void add_error() noexcept { errors_.fetch_add(1, std::memory_order_relaxed); }
  [[nodiscard]] StageStatsSnapshot snapshot() const noexcept;

 private:
  LatencyHistogram histogram_;
  std::atomic<std::uint64_t> frames_{0};
  std::atomic<std::uint64_t> drops_{0};
  std::atomic<std::uint64_t> errors_{0};
  std::atomic<Nanos> min_ns_{0};
  std::atomic<Nanos> max_ns_{0};
};

}  // namespace ge::core
