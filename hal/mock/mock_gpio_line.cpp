#include "hal/mock/mock_gpio_line.hpp"

namespace ge::hal::mock {

using core::ErrorCode;
using core::make_error;
using core::Status;

MockGpioLine::MockGpioLine(GpioDirection direction, bool initial_level, std::size_t edge_capacity)
    : direction_(direction),
      input_level_(initial_level),
      last_set_(initial_level),
      frozen_level_(initial_level),
      edges_(edge_capacity) {}

Status MockGpioLine::set_value(bool high) noexcept {
  const FaultAction fault = faults_.on_call();
  if (fault.disconnected) return injected_disconnect();
  if (direction_ != GpioDirection::kOutput) {
    return make_error(ErrorCode::kNotSupported, "MockGpioLine::set_value: line is an input");
  }
  if (fault.error != ErrorCode::kOk) return injected_error(fault.error);
  if (high != last_set_) ++transition_count_;
  ++set_count_;
  last_set_ = high;
  // A stuck-at line accepts the write but its level does not follow.
  if (!fault.stuck) frozen_level_ = level();
  return Status::ok_status();
}

core::Result<bool> MockGpioLine::get_value() noexcept {
  const FaultAction fault = faults_.on_call();
  if (fault.disconnected) return injected_disconnect();
  if (fault.error != ErrorCode::kOk) return injected_error(fault.error);
  if (fault.stuck) return frozen_level_;
  frozen_level_ = level();
  return frozen_level_;
}

core::Result<EdgeEvent> MockGpioLine::read_edge(core::Nanos /*timeout_ns: never waits*/) noexcept {
  const FaultAction fault = faults_.on_call();
  if (fault.disconnected) return injected_disconnect();
  if (direction_ != GpioDirection::kInput) {
    return make_error(ErrorCode::kNotSupported, "MockGpioLine::read_edge: line is an output");
  }
  if (fault.error != ErrorCode::kOk) return injected_error(fault.error);
  if (fault.stuck) {
    // A stuck-at line makes no edges: what the script says happened meanwhile is lost.
    edges_.clear();
    return make_error(ErrorCode::kWouldBlock, "MockGpioLine::read_edge: line stuck (injected)");
  }
  if (edges_.empty()) {
    return make_error(ErrorCode::kWouldBlock, "MockGpioLine::read_edge: no edge queued");
  }
  EdgeEvent event = edges_.front();
  edges_.pop();
  // The line moved even if its event is lost.
  input_level_ = event.edge == Edge::kRising;
  frozen_level_ = input_level_;  // not stuck here: stuck calls returned above
  if (fault.drop) {
    return make_error(ErrorCode::kWouldBlock, "MockGpioLine::read_edge: edge dropped (injected)");
  }
  event.stamp_ns -= fault.lag_ns;
  return event;
}

void MockGpioLine::set_level(bool high) noexcept {
  input_level_ = high;
  if (!faults_.stuck()) frozen_level_ = level();
}

Status MockGpioLine::push_edge(const EdgeEvent& event) noexcept {
  if (direction_ != GpioDirection::kInput) {
    return make_error(ErrorCode::kNotSupported, "MockGpioLine::push_edge: line is an output");
  }
  if (!edges_.push(event)) {
    return make_error(ErrorCode::kExhausted, "MockGpioLine::push_edge: edge queue full");
  }
  return Status::ok_status();
}

}  // namespace ge::hal::mock
