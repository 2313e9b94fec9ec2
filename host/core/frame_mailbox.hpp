#pragma once
// A one-slot hand-off where the freshest frame wins: the producer never waits and never
// fails; publishing over an unconsumed frame hands the stale one back to the producer,
// which releases it to the pool and counts the drop. Used between capture and the first
// processing stage, so a slow pipeline processes the newest image, not a queue of old ones.

#include <atomic>
#include <cstdint>

#include "host/core/frame_pool.hpp"

namespace ge::core {

class FrameMailbox {
 public:
  // Producer. Returns the frame it displaced (invalid when the slot was empty).
  [[nodiscard]] FrameHandle publish(FrameHandle h) noexcept {
    // acq_rel: release makes the frame's contents visible to the consumer that takes it;
    // acquire makes the consumer-side state of a displaced frame (none: it was never
    // taken) consistent for the producer that now owns it again.
    return FrameHandle{slot_.exchange(h.index, std::memory_order_acq_rel)};
  }

  // Consumer. The newest frame, or an invalid handle when none is waiting.
  [[nodiscard]] FrameHandle take() noexcept {
    // Cheap check first so an idle consumer does not write the shared line.
    if (slot_.load(std::memory_order_relaxed) == FrameHandle::kInvalid) return FrameHandle{};
    // Acquire pairs with the producer's release in publish().
    return FrameHandle{slot_.exchange(FrameHandle::kInvalid, std::memory_order_acq_rel)};
  }

 private:
  alignas(64) std::atomic<std::uint32_t> slot_{FrameHandle::kInvalid};
};

}  // namespace ge::core
