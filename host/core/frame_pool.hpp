#pragma once
// Fixed-capacity pool of frame records. Rings carry FrameHandles (an index), never pixels.
//
// All records are built at start-up by a factory that sizes their buffers from the config;
// afterwards acquire() and release() neither allocate nor lock. The free list is a Treiber
// stack of indices whose head carries a tag, so a slot released and re-acquired between a
// reader's load and its compare-exchange cannot be mistaken for the old head (ABA).
// acquire() and release() may be called from any thread.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

namespace ge::core {

struct FrameHandle {
  static constexpr std::uint32_t kInvalid = std::numeric_limits<std::uint32_t>::max();
  std::uint32_t index = kInvalid;
  [[nodiscard]] constexpr bool valid() const noexcept { return index != kInvalid; }
};

template <typename Record>
class FramePool {
 public:
  // make(i) builds record i. Start-up only.
  template <typename Factory>
  FramePool(std::size_t capacity, Factory&& make) : next_(capacity) {
    records_.reserve(capacity);
    for (std::size_t i = 0; i < capacity; ++i) records_.push_back(make(i));
    for (std::size_t i = 0; i < capacity; ++i) {
      next_[i].store(i + 1 < capacity ? static_cast<std::uint32_t>(i + 1) : kEnd,
                     std::memory_order_relaxed);
    }
    head_.store(pack(0, capacity > 0 ? 0u : kEnd), std::memory_order_release);
    free_count_.store(capacity, std::memory_order_relaxed);
  }

  FramePool(const FramePool&) = delete;
  FramePool& operator=(const FramePool&) = delete;

  [[nodiscard]] std::size_t capacity() const noexcept { return records_.size(); }
  [[nodiscard]] std::size_t free_approx() const noexcept {
    return free_count_.load(std::memory_order_relaxed);
  }

  // An unused record, or an invalid handle when all are in use (pool exhausted).
  [[nodiscard]] FrameHandle acquire() noexcept {
    // Acquire: the next_ link of the head we read was written by the releasing thread
    // before its release-CAS published it.
    std::uint64_t head = head_.load(std::memory_order_acquire);
    for (;;) {
      const std::uint32_t index = index_of(head);
      if (index == kEnd) return FrameHandle{};
      const std::uint32_t next = next_[index].load(std::memory_order_relaxed);
      if (head_.compare_exchange_weak(head, pack(tag_of(head) + 1, next), std::memory_order_acquire,
                                      std::memory_order_acquire)) {
        free_count_.fetch_sub(1, std::memory_order_relaxed);
        return FrameHandle{index};
      }
    }
  }

  // Returns a record to the pool. Precondition: h came from acquire() and is released once.
  void release(FrameHandle h) noexcept {
    std::uint64_t head = head_.load(std::memory_order_relaxed);
    for (;;) {
      next_[h.index].store(index_of(head), std::memory_order_relaxed);
      // Release: the record's contents and the link above are visible to the next acquirer.
      if (head_.compare_exchange_weak(head, pack(tag_of(head) + 1, h.index),
                                      std::memory_order_release, std::memory_order_relaxed)) {
        free_count_.fetch_add(1, std::memory_order_relaxed);
        return;
      }
    }
  }

  [[nodiscard]] Record& operator[](FrameHandle h) noexcept { return records_[h.index]; }
  [[nodiscard]] const Record& operator[](FrameHandle h) const noexcept { return records_[h.index]; }

 private:
  static constexpr std::uint32_t kEnd = std::numeric_limits<std::uint32_t>::max();
  static constexpr std::uint64_t pack(std::uint64_t tag, std::uint32_t index) noexcept {
    return (tag << 32) | index;
  }
  static constexpr std::uint32_t index_of(std::uint64_t v) noexcept {
    return static_cast<std::uint32_t>(v);
  }
  static constexpr std::uint32_t tag_of(std::uint64_t v) noexcept {
    return static_cast<std::uint32_t>(v >> 32);
  }

  std::vector<Record> records_;
  std::vector<std::atomic<std::uint32_t>> next_;
  std::atomic<std::uint64_t> head_{0};
  std::atomic<std::size_t> free_count_{0};
};

}  // namespace ge::core
