// Hand-off between two threads: the lock-free SPSC ring against a mutex + condition
// variable queue, in the same run.
//  - Throughput: the producer pushes N items as fast as the consumer takes them.
//  - Round trip: one item goes A -> B and back through a second queue (ping-pong); half
//    the round trip is the one-way hand-off latency.

#include <benchmark/benchmark.h>

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <thread>

#include "host/core/spsc_ring.hpp"

namespace {

// The conventional alternative: a bounded queue guarded by a mutex, consumers woken by a
// condition variable.
class MutexQueue {
 public:
  explicit MutexQueue(std::size_t capacity) : capacity_(capacity) {}
  void push(std::uint64_t v) {
    std::unique_lock lock(m_);
    not_full_.wait(lock, [&] { return q_.size() < capacity_; });
    q_.push_back(v);
    not_empty_.notify_one();
  }
  std::uint64_t pop() {
    std::unique_lock lock(m_);
    not_empty_.wait(lock, [&] { return !q_.empty(); });
    const std::uint64_t v = q_.front();
    q_.pop_front();
    not_full_.notify_one();
    return v;
  }

 private:
  std::mutex m_;
  std::condition_variable not_empty_, not_full_;
  std::deque<std::uint64_t> q_;
  std::size_t capacity_;
};

constexpr std::uint64_t kItems = 200'000;
constexpr std::size_t kCapacity = 256;

void push_spin(ge::core::SpscRing<std::uint64_t>& r, std::uint64_t v) {
  while (!r.try_push(v)) {
  }
}
std::uint64_t pop_spin(ge::core::SpscRing<std::uint64_t>& r) {
  std::uint64_t* p;
  while ((p = r.front()) == nullptr) {
  }
  const std::uint64_t v = *p;
  r.pop();
  return v;
}

void BM_Throughput_SpscRing(benchmark::State& state) {
  for (auto _ : state) {
    ge::core::SpscRing<std::uint64_t> ring(kCapacity);
    std::thread producer([&] {
      for (std::uint64_t i = 0; i < kItems; ++i) push_spin(ring, i);
    });
    std::uint64_t sum = 0;
    for (std::uint64_t i = 0; i < kItems; ++i) sum += pop_spin(ring);
    producer.join();
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kItems));
}

void BM_Throughput_MutexCondvar(benchmark::State& state) {
  for (auto _ : state) {
    MutexQueue q(kCapacity);
    std::thread producer([&] {
      for (std::uint64_t i = 0; i < kItems; ++i) q.push(i);
    });
    std::uint64_t sum = 0;
    for (std::uint64_t i = 0; i < kItems; ++i) sum += q.pop();
    producer.join();
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kItems));
}

constexpr std::uint64_t kRoundTrips = 20'000;

void BM_RoundTrip_SpscRing(benchmark::State& state) {
  for (auto _ : state) {
    ge::core::SpscRing<std::uint64_t> there(kCapacity), back(kCapacity);
    std::thread echo([&] {
      for (std::uint64_t i = 0; i < kRoundTrips; ++i) push_spin(back, pop_spin(there));
    });
    for (std::uint64_t i = 0; i < kRoundTrips; ++i) {
      push_spin(there, i);
      benchmark::DoNotOptimize(pop_spin(back));
    }
    echo.join();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kRoundTrips));
}

void BM_RoundTrip_MutexCondvar(benchmark::State& state) {
  for (auto _ : state) {
    MutexQueue there(kCapacity), back(kCapacity);
    std::thread echo([&] {
      for (std::uint64_t i = 0; i < kRoundTrips; ++i) back.push(there.pop());
    });
    for (std::uint64_t i = 0; i < kRoundTrips; ++i) {
      there.push(i);
      benchmark::DoNotOptimize(back.pop());
    }
    echo.join();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kRoundTrips));
}

}  // namespace

BENCHMARK(BM_Throughput_SpscRing)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Throughput_MutexCondvar)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RoundTrip_SpscRing)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RoundTrip_MutexCondvar)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
