#pragma once
// One GPIO line: an output (e.g. an ultrasonic trigger) or an input with edge events
// (e.g. an echo pin) stamped by the kernel.

#include <cstdint>

#include "host/core/clock.hpp"
#include "host/core/result.hpp"

namespace ge::hal {

enum class Edge : std::uint8_t { kRising, kFalling };

struct EdgeEvent {
  Edge edge = Edge::kRising;
  core::Nanos stamp_ns = 0;  // kernel timestamp of the edge
};

class GpioLine {
 public:
  virtual ~GpioLine() = default;
  // Output lines. Errors: kNotSupported on an input line, kDisconnected, kIo.
  [[nodiscard]] virtual core::Status set_value(bool high) noexcept = 0;
  [[nodiscard]] virtual core::Result<bool> get_value() noexcept = 0;
  // Input lines with edge detection: the next edge, waiting at most timeout_ns.
  // Errors: kWouldBlock (no edge in time), kNotSupported, kDisconnected, kIo.
  [[nodiscard]] virtual core::Result<EdgeEvent> read_edge(core::Nanos timeout_ns) noexcept = 0;
};

}  // namespace ge::hal
