#pragma once
// MockGpioLine: an output that records what it was set to, or an input that plays back a
// scripted queue of edge events. Behaviour and knobs: README.md.

#include <cstddef>
#include <cstdint>

#include "hal/gpio_line.hpp"
#include "hal/mock/fault_script.hpp"
#include "hal/mock/fixed_ring.hpp"

namespace ge::hal::mock {

enum class GpioDirection : std::uint8_t { kInput, kOutput };

class MockGpioLine final : public GpioLine {
 public:
  static constexpr std::size_t kDefaultEdgeCapacity = 64;

  // Allocates the edge queue here only.
  explicit MockGpioLine(GpioDirection direction, bool initial_level = false,
                        std::size_t edge_capacity = kDefaultEdgeCapacity);

  [[nodiscard]] core::Status set_value(bool high) noexcept override;
  [[nodiscard]] core::Result<bool> get_value() noexcept override;
  [[nodiscard]] core::Result<EdgeEvent> read_edge(core::Nanos timeout_ns) noexcept override;

  // Input: queues an edge for read_edge(). kExhausted when the queue is full,
  // kNotSupported on an output line.
  [[nodiscard]] core::Status push_edge(const EdgeEvent& event) noexcept;
  // Input: sets the level get_value() reports, without an edge event.
  void set_level(bool high) noexcept;
  [[nodiscard]] std::size_t edges_pending() const noexcept { return edges_.size(); }

  // Output: what set_value() did. set_count counts accepted calls, transitions the ones
  // that changed the value.
  [[nodiscard]] std::uint64_t set_count() const noexcept { return set_count_; }
  [[nodiscard]] std::uint64_t transition_count() const noexcept { return transition_count_; }
  [[nodiscard]] bool last_value() const noexcept { return last_set_; }

  [[nodiscard]] GpioDirection direction() const noexcept { return direction_; }
  // One script for set_value(), get_value() and read_edge(): every call to any counts.
  [[nodiscard]] FaultScript& faults() noexcept { return faults_; }

 private:
  [[nodiscard]] bool level() const noexcept {
    return direction_ == GpioDirection::kOutput ? last_set_ : input_level_;
  }

  GpioDirection direction_;
  bool input_level_;   // input: level after the last edge consumed, or set_level()
  bool last_set_;      // output: the last value set_value() was asked for
  bool frozen_level_;  // equals level() whenever not stuck; what a stuck line shows
  std::uint64_t set_count_ = 0;
  std::uint64_t transition_count_ = 0;
  FixedRing<EdgeEvent> edges_;
  FaultScript faults_;
};

}  // namespace ge::hal::mock
