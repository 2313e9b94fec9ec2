#pragma once
// Fixed-capacity FIFO behind the mocks' queues (CAN frames, serial bytes, GPIO edges).
// Storage is allocated once, in the constructor, so push and pop on a data path never
// touch the heap. Single-threaded, like the mocks that use it.

#include <cstddef>
#include <vector>

namespace ge::hal::mock {

template <typename T>
class FixedRing {
 public:
  explicit FixedRing(std::size_t capacity) : slots_(capacity) {}

  [[nodiscard]] std::size_t capacity() const noexcept { return slots_.size(); }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] std::size_t free_space() const noexcept { return slots_.size() - size_; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] bool full() const noexcept { return size_ == slots_.size(); }

  // False, and the ring unchanged, when full.
  [[nodiscard]] bool push(const T& value) noexcept {
    if (full()) return false;
    slots_[(head_ + size_) % slots_.size()] = value;
    ++size_;
    return true;
  }
  // Precondition for front() and pop(): !empty().
  [[nodiscard]] const T& front() const noexcept { return slots_[head_]; }
  void pop() noexcept {
    head_ = (head_ + 1) % slots_.size();
    --size_;
  }
  void clear() noexcept {
    head_ = 0;
    size_ = 0;
  }

 private:
  std::vector<T> slots_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace ge::hal::mock
