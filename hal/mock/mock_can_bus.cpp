#include "hal/mock/mock_can_bus.hpp"

namespace ge::hal::mock {

using core::ErrorCode;
using core::make_error;
using core::Status;

namespace {
constexpr std::uint32_t kMaxStandardId = 0x7FF;
constexpr std::uint32_t kMaxExtendedId = 0x1FFFFFFF;
}  // namespace

MockCanBus::MockCanBus(const core::Clock& clock, std::size_t queue_capacity)
    : clock_(clock), rx_(queue_capacity), sent_(queue_capacity) {}

MockCanBus::~MockCanBus() {
  disconnect_peer();
}

MockCanBusPair MockCanBus::make_pair(const core::Clock& clock, std::size_t queue_capacity) {
  return MockCanBusPair(clock, queue_capacity);
}

void MockCanBus::connect(MockCanBus& peer) noexcept {
  if (&peer == this) return;
  disconnect_peer();
  peer.disconnect_peer();
  peer_ = &peer;
  peer.peer_ = this;
}

void MockCanBus::disconnect_peer() noexcept {
  if (peer_ != nullptr) peer_->peer_ = nullptr;
  peer_ = nullptr;
}

Status MockCanBus::send(const CanFrame& frame) noexcept {
  const FaultAction fault = tx_faults_.on_call();
  if (fault.disconnected) return injected_disconnect();
  if (frame.dlc > 8 || frame.id > (frame.extended ? kMaxExtendedId : kMaxStandardId)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "MockCanBus::send: dlc > 8, or id beyond 11 bits (29 if extended)");
  }
  if (state_ == CanBusState::kBusOff || state_ == CanBusState::kDown) {
    return make_error(ErrorCode::kStopped,
                      "MockCanBus::send: bus-off or down; set_state(kActive) to restart");
  }
  if (fault.error != ErrorCode::kOk) return injected_error(fault.error);
  if (fault.drop) {
    // Lost on the wire: the sender believes it went out.
    ++sent_count_;
    return Status::ok_status();
  }
  const bool queued = peer_ != nullptr ? peer_->enqueue_rx(frame) : sent_.push(frame);
  if (!queued) {
    return make_error(ErrorCode::kExhausted,
                      "MockCanBus::send: transmit queue full; the receiving end must drain it");
  }
  ++sent_count_;
  return Status::ok_status();
}

core::Result<CanFrame> MockCanBus::receive(core::Nanos /*timeout_ns: never waits*/) noexcept {
  const FaultAction fault = rx_faults_.on_call();
  if (fault.disconnected) return injected_disconnect();
  if (fault.error != ErrorCode::kOk) return injected_error(fault.error);
  if (fault.stuck && delivered_) {
    CanFrame again = *delivered_;
    again.stamp_ns = clock_.now_ns() - fault.lag_ns;
    return again;
  }
  // Frames the filters reject are discarded here, as the kernel would never have queued them.
  while (!rx_.empty() && !passes_filters(rx_.front())) rx_.pop();
  if (rx_.empty()) {
    return make_error(ErrorCode::kWouldBlock, "MockCanBus::receive: no frame queued");
  }
  CanFrame frame = rx_.front();
  rx_.pop();
  if (fault.drop) {
    return make_error(ErrorCode::kWouldBlock, "MockCanBus::receive: frame dropped (injected)");
  }
  delivered_ = frame;
  frame.stamp_ns -= fault.lag_ns;
  return frame;
}

Status MockCanBus::set_filters(std::span<const CanFilter> filters) {
  if (filters.size() > kMaxFilters) {
    return make_error(ErrorCode::kInvalidArgument,
                      "MockCanBus::set_filters: more than kMaxFilters filters");
  }
  filter_count_ = filters.size();
  for (std::size_t i = 0; i < filter_count_; ++i) filters_[i] = filters[i];
  return Status::ok_status();
}

Status MockCanBus::inject(const CanFrame& frame) noexcept {
  if (!enqueue_rx(frame)) {
    return make_error(ErrorCode::kExhausted, "MockCanBus::inject: receive queue full");
  }
  return Status::ok_status();
}

core::Result<CanFrame> MockCanBus::take_sent() noexcept {
  if (sent_.empty()) {
    return make_error(ErrorCode::kWouldBlock, "MockCanBus::take_sent: nothing sent");
  }
  CanFrame frame = sent_.front();
  sent_.pop();
  return frame;
}

void MockCanBus::unplug() noexcept {
  // after == 0 latches at once and cannot fail.
  static_cast<void>(rx_faults_.disconnect());
  static_cast<void>(tx_faults_.disconnect());
}

void MockCanBus::replug() noexcept {
  rx_faults_.reconnect();
  tx_faults_.reconnect();
}

bool MockCanBus::enqueue_rx(const CanFrame& frame) noexcept {
  CanFrame stamped = frame;
  stamped.stamp_ns = clock_.now_ns();
  return rx_.push(stamped);
}

bool MockCanBus::passes_filters(const CanFrame& frame) const noexcept {
  if (filter_count_ == 0) return true;
  for (std::size_t i = 0; i < filter_count_; ++i) {
    if (matches(filters_[i], frame)) return true;
  }
  return false;
}

}  // namespace ge::hal::mock
