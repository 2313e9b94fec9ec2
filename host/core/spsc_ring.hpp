#pragma once
// Bounded lock-free single-producer single-consumer ring (after rigtorp/SPSCQueue).
//
// - Capacity is a power of two fixed at construction (the only allocation); indices run
//   freely and are masked, so "full" and "empty" need no spare slot.
// - Producer and consumer indices live on separate cache lines; each side keeps a cached
//   copy of the other's index and reloads it (acquire) only when the cache says full/empty,
//   so in steady state a push or pop touches one shared line.
// - The consumer works in place: front() gives a pointer into the ring, pop() releases it.
//
// Overflow policy is the caller's: try_push() fails when full and the producer decides what
// to drop (the stages count every drop).

#include <atomic>
#include <cstddef>
#include <memory>
#include <new>
#include <type_traits>

namespace ge::core {

inline constexpr std::size_t kCacheLine = 64;

template <typename T>
class SpscRing {
  static_assert(std::is_nothrow_copy_assignable_v<T> || std::is_nothrow_move_assignable_v<T>);
  static_assert(std::is_nothrow_default_constructible_v<T>);

 public:
  // capacity: a power of two >= 2. Start-up only (allocates the slots).
  explicit SpscRing(std::size_t capacity)
      : mask_(capacity - 1), slots_(std::make_unique<T[]>(capacity)) {}

  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  [[nodiscard]] static constexpr bool valid_capacity(std::size_t c) noexcept {
    return c >= 2 && (c & (c - 1)) == 0;
  }
  [[nodiscard]] std::size_t capacity() const noexcept { return mask_ + 1; }

  // Producer side. Returns false (and leaves the ring unchanged) when full.
  [[nodiscard]] bool try_push(const T& value) noexcept {
    // Our own index: only this thread writes it, relaxed is enough.
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ > mask_) {
      // Cache says full: reload the consumer's index. Acquire pairs with the consumer's
      // release in pop(), so its reads of the slot we are about to overwrite are done.
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ > mask_) return false;
    }
    slots_[head & mask_] = value;
    // Release: the slot write above is visible before the consumer sees the new head.
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer side. The oldest element, or nullptr when empty. Valid until pop().
  [[nodiscard]] T* front() noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      // Cache says empty: reload the producer's index. Acquire pairs with the release in
      // try_push(), making the slot contents visible.
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return nullptr;
    }
    return &slots_[tail & mask_];
  }

  // Consumer side. Precondition: front() != nullptr.
  void pop() noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    // Release: our reads of the slot happen before the producer may reuse it.
    tail_.store(tail + 1, std::memory_order_release);
  }

  // Either side; a snapshot that may be stale by the time it is used.
  [[nodiscard]] std::size_t size_approx() const noexcept {
    const std::size_t head = head_.load(std::memory_order_acquire);
    const std::size_t tail = tail_.load(std::memory_order_acquire);
    return head - tail;
  }
  [[nodiscard]] bool empty_approx() const noexcept { return size_approx() == 0; }

 private:
  const std::size_t mask_;
  const std::unique_ptr<T[]> slots_;
  // Producer's line: its index and its cache of the consumer's.
  alignas(kCacheLine) std::atomic<std::size_t> head_{0};
  std::size_t tail_cache_ = 0;
  // Consumer's line.
  alignas(kCacheLine) std::atomic<std::size_t> tail_{0};
  std::size_t head_cache_ = 0;
  // Keep whatever follows the ring off the consumer's line.
  [[maybe_unused]] char pad_[kCacheLine - sizeof(std::atomic<std::size_t>) - sizeof(std::size_t)]{};
};

}  // namespace ge::core
