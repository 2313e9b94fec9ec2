#pragma once
// Time is injected: every component that needs "now" takes a Clock&. Production code uses
// MonotonicClock; the simulator and tests use ManualClock and step it in lockstep, so a run
// is reproducible and no test sleeps to synchronise.

#include <atomic>
#include <cstdint>
#include <ctime>

namespace ge::core {

// Nanoseconds on CLOCK_MONOTONIC (the clock V4L2 and SocketCAN stamp with), or the
// manual clock's own epoch in tests.
using Nanos = std::int64_t;

constexpr Nanos kNanosPerMicro = 1'000;
constexpr Nanos kNanosPerMilli = 1'000'000;
constexpr Nanos kNanosPerSecond = 1'000'000'000;

class Clock {
 public:
  virtual ~Clock() = default;
  [[nodiscard]] virtual Nanos now_ns() const noexcept = 0;
};

// CLOCK_MONOTONIC now. For drivers' own deadlines (a poll() timeout, a trigger pulse), which
// are the kernel's time rather than the pipeline's injected one.
[[nodiscard]] inline Nanos monotonic_now_ns() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<Nanos>(ts.tv_sec) * kNanosPerSecond + ts.tv_nsec;
}

class MonotonicClock final : public Clock {
 public:
  [[nodiscard]] Nanos now_ns() const noexcept override { return monotonic_now_ns(); }
};

// A clock that moves only when told to. Safe to read from any thread while one thread
// steps it: the time is a single atomic (release on write, acquire on read, so whatever the
// stepping thread wrote before advancing is visible to a reader that sees the new time).
class ManualClock final : public Clock {
 public:
  explicit ManualClock(Nanos start_ns = 0) noexcept : now_(start_ns) {}
  [[nodiscard]] Nanos now_ns() const noexcept override {
    return now_.load(std::memory_order_acquire);
  }
  void advance(Nanos dt_ns) noexcept { now_.fetch_add(dt_ns, std::memory_order_acq_rel); }
  void set(Nanos t_ns) noexcept { now_.store(t_ns, std::memory_order_release); }

 private:
  std::atomic<Nanos> now_;
};

}  // namespace ge::core
