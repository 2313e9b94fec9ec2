#include "hal/mock/mock_serial_port.hpp"

#include <algorithm>

namespace ge::hal::mock {

using core::ErrorCode;
using core::make_error;
using core::Status;

namespace {

// All or nothing, so a test never sees half a message it did not ask for.
[[nodiscard]] bool push_all(FixedRing<std::uint8_t>& ring,
                            std::span<const std::uint8_t> bytes) noexcept {
  if (ring.free_space() < bytes.size()) return false;
  for (const std::uint8_t b : bytes) static_cast<void>(ring.push(b));
  return true;
}

}  // namespace

MockSerialPort::MockSerialPort(std::size_t capacity) : rx_(capacity), written_(capacity) {}

MockSerialPort::~MockSerialPort() {
  disconnect_peer();
}

MockSerialPortPair MockSerialPort::make_pair(std::size_t capacity) {
  return MockSerialPortPair(capacity);
}

void MockSerialPort::connect(MockSerialPort& peer) noexcept {
  if (&peer == this) return;
  disconnect_peer();
  peer.disconnect_peer();
  peer_ = &peer;
  peer.peer_ = this;
}

void MockSerialPort::disconnect_peer() noexcept {
  if (peer_ != nullptr) peer_->peer_ = nullptr;
  peer_ = nullptr;
}

Status MockSerialPort::write(std::span<const std::uint8_t> data) noexcept {
  const FaultAction fault = tx_faults_.on_call();
  if (fault.disconnected) return injected_disconnect();
  if (fault.error != ErrorCode::kOk) return injected_error(fault.error);
  // Lost on the wire: the writer believes they went out.
  if (fault.drop) return Status::ok_status();
  FixedRing<std::uint8_t>& dst = peer_ != nullptr ? peer_->rx_ : written_;
  if (!push_all(dst, data)) {
    return make_error(ErrorCode::kTimeout,
                      "MockSerialPort::write: no room for all of data (far end must read, or test "
                      "must take_written()); nothing written");
  }
  return Status::ok_status();
}

core::Result<std::size_t> MockSerialPort::read(std::span<std::uint8_t> buf,
                                               core::Nanos /*timeout_ns: never waits*/) noexcept {
  const FaultAction fault = rx_faults_.on_call();
  if (fault.disconnected) return injected_disconnect();
  if (buf.empty()) {
    return make_error(ErrorCode::kInvalidArgument,
                      "MockSerialPort::read: empty buffer; pass room for at least one byte");
  }
  if (fault.error != ErrorCode::kOk) return injected_error(fault.error);
  if (rx_.empty()) return make_error(ErrorCode::kWouldBlock, "MockSerialPort::read: no input");
  std::size_t n = std::min(buf.size(), rx_.size());
  if (max_read_chunk_ > 0) n = std::min(n, max_read_chunk_);
  for (std::size_t i = 0; i < n; ++i) {
    buf[i] = rx_.front();
    rx_.pop();
  }
  if (fault.drop) {
    // The bytes this read would have returned are lost, as in a UART overrun.
    return make_error(ErrorCode::kWouldBlock, "MockSerialPort::read: bytes dropped (injected)");
  }
  return n;
}

Status MockSerialPort::inject(std::span<const std::uint8_t> bytes) noexcept {
  if (!push_all(rx_, bytes)) {
    return make_error(ErrorCode::kExhausted, "MockSerialPort::inject: input ring too small");
  }
  return Status::ok_status();
}

Status MockSerialPort::inject_garbage(std::size_t count, std::uint32_t seed) noexcept {
  if (rx_.free_space() < count) {
    return make_error(ErrorCode::kExhausted,
                      "MockSerialPort::inject_garbage: input ring too small");
  }
  std::uint32_t x = seed != 0 ? seed : 1u;  // xorshift32 has a fixed point at 0
  for (std::size_t i = 0; i < count; ++i) {
    // Marsaglia, "Xorshift RNGs" (2003), the 13/17/5 triple.
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    static_cast<void>(rx_.push(static_cast<std::uint8_t>(x >> 24)));
  }
  return Status::ok_status();
}

std::size_t MockSerialPort::take_written(std::span<std::uint8_t> out) noexcept {
  const std::size_t n = std::min(out.size(), written_.size());
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = written_.front();
    written_.pop();
  }
  return n;
}

void MockSerialPort::unplug() noexcept {
  // after == 0 latches at once and cannot fail.
  static_cast<void>(rx_faults_.disconnect());
  static_cast<void>(tx_faults_.disconnect());
}

void MockSerialPort::replug() noexcept {
  rx_faults_.reconnect();
  tx_faults_.reconnect();
}

}  // namespace ge::hal::mock
