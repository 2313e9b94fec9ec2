#pragma once
// MockCanBus: one end of a CAN bus. Two ends connected with connect() (or built together as
// a MockCanBusPair) deliver to each other; an unconnected end keeps what it sends for the
// test to take. Fixed-capacity queues. Behaviour and knobs: README.md.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "hal/can_bus.hpp"
#include "hal/mock/fault_script.hpp"
#include "hal/mock/fixed_ring.hpp"

namespace ge::hal::mock {

struct MockCanBusPair;

class MockCanBus final : public CanBus {
 public:
  static constexpr std::size_t kDefaultQueueCapacity = 64;
  static constexpr std::size_t kMaxFilters = 16;  // a SocketCAN socket takes more; 16 is plenty

  // Allocates both queues (receive, and sent-while-unconnected) here only.
  explicit MockCanBus(const core::Clock& clock, std::size_t queue_capacity = kDefaultQueueCapacity);
  ~MockCanBus() override;
  // The peer holds a pointer to this end: an end cannot be copied or moved.
  MockCanBus(const MockCanBus&) = delete;
  MockCanBus& operator=(const MockCanBus&) = delete;

  // Two ends on one clock, already connected.
  [[nodiscard]] static MockCanBusPair make_pair(const core::Clock& clock,
                                                std::size_t queue_capacity = kDefaultQueueCapacity);
  // Connects this end and peer both ways, replacing any earlier peer of either.
  void connect(MockCanBus& peer) noexcept;
  void disconnect_peer() noexcept;
  [[nodiscard]] bool connected() const noexcept { return peer_ != nullptr; }

  [[nodiscard]] core::Status send(const CanFrame& frame) noexcept override;
  [[nodiscard]] core::Result<CanFrame> receive(core::Nanos timeout_ns) noexcept override;
  [[nodiscard]] core::Status set_filters(std::span<const CanFilter> filters) override;
  [[nodiscard]] CanBusState state() const noexcept override { return state_; }

  // kBusOff and kDown make send() return kStopped. Only this end is affected.
  void set_state(CanBusState state) noexcept { state_ = state; }
  // Queues a frame as if it came off the bus (stamped now). kExhausted when the queue is full.
  [[nodiscard]] core::Status inject(const CanFrame& frame) noexcept;
  // Unconnected end: the oldest frame send() accepted. kWouldBlock when none.
  [[nodiscard]] core::Result<CanFrame> take_sent() noexcept;
  [[nodiscard]] std::size_t rx_pending() const noexcept { return rx_.size(); }
  // Frames send() accepted (including ones dropped by the tx script).
  [[nodiscard]] std::uint64_t sent_count() const noexcept { return sent_count_; }

  [[nodiscard]] FaultScript& rx_faults() noexcept { return rx_faults_; }  // receive() calls
  [[nodiscard]] FaultScript& tx_faults() noexcept { return tx_faults_; }  // send() calls
  // The cable: disconnect / reconnect both scripts at once.
  void unplug() noexcept;
  void replug() noexcept;

 private:
  [[nodiscard]] bool enqueue_rx(const CanFrame& frame) noexcept;
  [[nodiscard]] bool passes_filters(const CanFrame& frame) const noexcept;

  const core::Clock& clock_;
  MockCanBus* peer_ = nullptr;
  FixedRing<CanFrame> rx_;
  FixedRing<CanFrame> sent_;
  std::array<CanFilter, kMaxFilters> filters_{};
  std::size_t filter_count_ = 0;
  CanBusState state_ = CanBusState::kActive;
  std::uint64_t sent_count_ = 0;
  FaultScript rx_faults_;
  FaultScript tx_faults_;
  std::optional<CanFrame> delivered_;  // replayed while stuck
};

struct MockCanBusPair {
  MockCanBusPair(const core::Clock& clock, std::size_t queue_capacity)
      : a(clock, queue_capacity), b(clock, queue_capacity) {
    a.connect(b);
  }
  MockCanBus a;
  MockCanBus b;
};

}  // namespace ge::hal::mock
