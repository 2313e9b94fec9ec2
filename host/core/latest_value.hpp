#pragma once
// Latest-value channel: one writer publishes state (pose, grid, status); any number of
// readers take the newest complete copy, never a torn one, and learn how many updates they
// missed. A seqlock: the writer never waits; a reader retries while a write is in flight.
// Sized for state of up to a few kilobytes (a copy per read).
//
// The payload is stored as relaxed atomic words, so concurrent access is well defined in
// the C++ memory model (Boehm, "Can seqlocks get along with programming language memory
// models?", 2012) and ThreadSanitizer sees no race.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "host/core/spsc_ring.hpp"

namespace ge::core {

template <typename T>
class LatestValue {
  static_assert(std::is_trivially_copyable_v<T>, "LatestValue carries trivially copyable T");

 public:
  struct Read {
    T value;
    std::uint64_t generation;  // 0: nothing published yet; n: the n-th publish
    std::uint64_t missed;      // publishes this reader never saw (since its previous read,
                               // or since the start on its first read)
  };

  // Writer side (one thread). Wait-free.
  void publish(const T& value) noexcept {
    const std::uint64_t seq = seq_.load(std::memory_order_relaxed);
    // Odd sequence: write in progress.
    seq_.store(seq + 1, std::memory_order_relaxed);
    Words words;
    std::memcpy(words.w, &value, sizeof(T));
    // Release on each payload word: the odd sequence above is ordered before it, so a
    // reader whose acquire load sees a new word also sees the odd (or a later) sequence.
    // (Fence-free on purpose: ThreadSanitizer does not model atomic_thread_fence.)
    for (std::size_t i = 0; i < kWords; ++i) data_[i].store(words.w[i], std::memory_order_release);
    // Release: the payload is visible before the even sequence that marks it complete.
    seq_.store(seq + 2, std::memory_order_release);
  }

  // Reader side. last_generation is the reader's own cursor (start at 0); it is updated.
  // Returns false when nothing has been published yet.
  [[nodiscard]] bool read(Read& out, std::uint64_t& last_generation) const noexcept {
    Words words;
    std::uint64_t s1 = 0;
    for (;;) {
      // Acquire pairs with the writer's final release store: payload of seq s1 is visible.
      s1 = seq_.load(std::memory_order_acquire);
      if (s1 & 1u) continue;  // write in progress
      // Acquire on each word keeps the sequence re-check below after the payload loads and
      // pairs with the writer's release stores (see publish()).
      for (std::size_t i = 0; i < kWords; ++i)
        words.w[i] = data_[i].load(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == s1) break;  // no write overlapped
    }
    const std::uint64_t gen = s1 / 2;
    if (gen == 0) return false;
    std::memcpy(&out.value, words.w, sizeof(T));
    out.generation = gen;
    out.missed = gen > last_generation ? gen - last_generation - 1 : 0;
    last_generation = gen;
    return true;
  }

  [[nodiscard]] std::uint64_t generation() const noexcept {
    return seq_.load(std::memory_order_acquire) / 2;
  }

 private:
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;
  struct Words {
    std::uint64_t w[kWords];
  };
  alignas(kCacheLine) std::atomic<std::uint64_t> seq_{0};
  std::atomic<std::uint64_t> data_[kWords]{};
};

}  // namespace ge::core
