#include "host/core/stage_runner.hpp"

#include <gtest/gtest.h>
#include <sched.h>

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "host/core/clock.hpp"
#include "host/core/spsc_ring.hpp"

namespace ge::core {
namespace {

// Source: emits 1..limit into a ring (limit 0: forever), then finishes.
class CountingSource final : public Stage {
 public:
  CountingSource(SpscRing<std::uint64_t>& out, std::uint64_t limit)
      : Stage("source"), out_(out), limit_(limit) {}
  StepResult step() noexcept override {
    if (limit_ != 0 && next_ > limit_) return StepResult::kFinished;
    if (!out_.try_push(next_)) return StepResult::kBlocked;  // back-pressure for the test
    ++next_;
    return StepResult::kWorked;
  }
  bool is_source() const noexcept override { return true; }
  std::uint64_t emitted() const { return next_ - 1; }

 private:
  SpscRing<std::uint64_t>& out_;
  std::uint64_t limit_;
  std::uint64_t next_ = 1;
};

// Middle: squares into the next ring.
class Square final : public Stage {
 public:
  Square(SpscRing<std::uint64_t>& in, SpscRing<std::uint64_t>& out)
      : Stage("square"), in_(in), out_(out) {}
  StepResult step() noexcept override {
    std::uint64_t* v = in_.front();
    if (v == nullptr) return StepResult::kIdle;
    if (!out_.try_push(*v * *v)) return StepResult::kBlocked;
    in_.pop();
    return StepResult::kWorked;
  }

 private:
  SpscRing<std::uint64_t>& in_;
  SpscRing<std::uint64_t>& out_;
};

class Summer final : public Stage {
 public:
  explicit Summer(SpscRing<std::uint64_t>& in) : Stage("sum"), in_(in) {}
  StepResult step() noexcept override {
    std::uint64_t* v = in_.front();
    if (v == nullptr) return StepResult::kIdle;
    sum_ += *v;
    ++count_;
    in_.pop();
    return StepResult::kWorked;
  }
  std::uint64_t sum_ = 0;
  std::uint64_t count_ = 0;

 private:
  SpscRing<std::uint64_t>& in_;
};

struct Pipeline {
  explicit Pipeline(std::uint64_t limit) : source(a, limit), square(a, b), sum(b) {}
  SpscRing<std::uint64_t> a{8};
  SpscRing<std::uint64_t> b{8};
  CountingSource source;
  Square square;
  Summer sum;
};

std::uint64_t sum_of_squares(std::uint64_t n) {
  return n * (n + 1) * (2 * n + 1) / 6;
}

TEST(StageRunner, RunsAFiniteSourceToCompletionAndDrainsEveryItem) {
  MonotonicClock clock;
  Pipeline p(10'000);
  StageRunner runner(clock, [](std::string_view) {});
  runner.add_group({"src"}, {&p.source});
  runner.add_group({"square"}, {&p.square});
  runner.add_group({"sum"}, {&p.sum});
  ASSERT_TRUE(runner.start().ok());
  runner.join();
  EXPECT_TRUE(runner.finished());
  EXPECT_EQ(p.sum.count_, 10'000u);
  EXPECT_EQ(p.sum.sum_, sum_of_squares(10'000));
  EXPECT_EQ(p.square.stats().snapshot().frames, 10'000u);
}

TEST(StageRunner, StopDrainsWhatIsInFlight) {
  MonotonicClock clock;
  Pipeline p(0);  // endless source
  StageRunner runner(clock, [](std::string_view) {});
  runner.add_group({"src"}, {&p.source});
  runner.add_group({"rest"}, {&p.square, &p.sum});
  ASSERT_TRUE(runner.start().ok());
  while (p.sum.stats().snapshot().frames < 1000) std::this_thread::yield();
  runner.request_stop();
  runner.join();
  // Everything the source emitted reached the end: nothing was left in a ring.
  const std::uint64_t n = p.source.emitted();
  EXPECT_GE(n, 1000u);
  EXPECT_EQ(p.sum.count_, n);
  EXPECT_EQ(p.sum.sum_, sum_of_squares(n));
  EXPECT_TRUE(p.a.empty_approx());
  EXPECT_TRUE(p.b.empty_approx());
}

TEST(StageRunner, AbortStopsWithoutDraining) {
  MonotonicClock clock;
  Pipeline p(0);
  StageRunner runner(clock, [](std::string_view) {});
  runner.add_group({"all"}, {&p.source, &p.square, &p.sum});
  ASSERT_TRUE(runner.start().ok());
  while (p.sum.stats().snapshot().frames < 100) std::this_thread::yield();
  runner.abort();
  runner.join();
  EXPECT_TRUE(runner.finished());
}

TEST(StageRunner, StartTwiceIsAnError) {
  MonotonicClock clock;
  Pipeline p(1);
  StageRunner runner(clock, [](std::string_view) {});
  runner.add_group({"all"}, {&p.source, &p.square, &p.sum});
  ASSERT_TRUE(runner.start().ok());
  EXPECT_FALSE(runner.start().ok());
  runner.join();
}

TEST(StageRunner, StartWithoutStagesIsAnError) {
  MonotonicClock clock;
  StageRunner runner(clock, [](std::string_view) {});
  const Status s = runner.start();
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kInvalidArgument);
}

TEST(StageRunner, RecordsLatencyWithTheInjectedClock) {
  // A manual clock that nobody advances: every step measures 0 ns.
  ManualClock clock(1000);
  Pipeline p(50);
  StageRunner runner(clock, [](std::string_view) {});
  runner.add_group({"all"}, {&p.source, &p.square, &p.sum});
  ASSERT_TRUE(runner.start().ok());
  runner.join();
  const StageStatsSnapshot s = p.square.stats().snapshot();
  EXPECT_EQ(s.frames, 50u);
  EXPECT_EQ(s.max_ns, 0);
}

TEST(StageRunner, RealtimePriorityRefusedFallsBackWithOneLogLine) {
  MonotonicClock clock;
  Pipeline p(10);
  std::vector<std::string> lines;
  StageRunner runner(clock, [&](std::string_view l) { lines.emplace_back(l); });
  runner.add_group({"src", -1, 10}, {&p.source, &p.square, &p.sum});
  ASSERT_TRUE(runner.start().ok());
  runner.join();
  ASSERT_EQ(runner.thread_reports().size(), 1u);
  if (runner.thread_reports()[0].realtime) {
    EXPECT_TRUE(lines.empty());  // permitted here (root with rtprio): nothing to say
  } else {
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_NE(lines[0].find("SCHED_FIFO priority 10 not permitted"), std::string::npos) << lines[0];
    EXPECT_NE(lines[0].find("normal priority"), std::string::npos);
  }
  EXPECT_EQ(p.sum.count_, 10u);
}

// A CPU this process may run on. CPU 0 need not be one: CI containers are often confined to
// a cpuset (docker --cpuset-cpus=2,3), where pinning to CPU 0 fails with EINVAL.
int first_allowed_cpu() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) != 0) return -1;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &set)) return cpu;
  }
  return -1;
}

TEST(StageRunner, PinsToAnExistingCpu) {
  const int cpu = first_allowed_cpu();
  ASSERT_GE(cpu, 0) << "sched_getaffinity: no CPU in this process's affinity mask";
  MonotonicClock clock;
  Pipeline p(10);
  std::vector<std::string> lines;
  StageRunner runner(clock, [&](std::string_view l) { lines.emplace_back(l); });
  runner.add_group({"pinned", cpu, 0}, {&p.source, &p.square, &p.sum});
  ASSERT_TRUE(runner.start().ok());
  runner.join();
  EXPECT_TRUE(runner.thread_reports()[0].pinned);
  EXPECT_TRUE(lines.empty());
}

TEST(StageRunner, UnavailableCpuIsLoggedAndRunsUnpinned) {
  MonotonicClock clock;
  Pipeline p(10);
  std::vector<std::string> lines;
  StageRunner runner(clock, [&](std::string_view l) { lines.emplace_back(l); });
  runner.add_group({"pinned", 1000, 0}, {&p.source, &p.square, &p.sum});
  ASSERT_TRUE(runner.start().ok());
  runner.join();
  EXPECT_FALSE(runner.thread_reports()[0].pinned);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("cannot pin to CPU 1000"), std::string::npos) << lines[0];
  EXPECT_EQ(p.sum.count_, 10u);
}

}  // namespace
}  // namespace ge::core
