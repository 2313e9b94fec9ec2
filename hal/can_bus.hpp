#pragma once
// CAN bus (classic CAN, 8-byte payloads).

#include <array>
#include <cstdint>
#include <span>

#include "host/core/clock.hpp"
#include "host/core/result.hpp"

namespace ge::hal {

struct CanFrame {
  std::uint32_t id = 0;  // 11-bit standard or 29-bit extended identifier
  bool extended = false;
  bool remote = false;   // remote transmission request
  std::uint8_t dlc = 0;  // 0..8
  std::array<std::uint8_t, 8> data{};
  core::Nanos stamp_ns = 0;  // receive time (kernel timestamp where available)
};

// A frame passes when (frame.id & mask) == (id & mask) and the extended flags agree.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = false;
};

[[nodiscard]] constexpr bool matches(const CanFilter& f, const CanFrame& fr) noexcept {
  return f.extended == fr.extended && (fr.id & f.mask) == (f.id & f.mask);
}

enum class CanBusState : std::uint8_t {
  kActive,   // error-active, normal
  kWarning,  // error counters above 96
  kPassive,  // error-passive
  kBusOff,   // controller off the bus; needs a restart
  kDown,     // interface not up / not opened
};

[[nodiscard]] constexpr const char* to_string(CanBusState s) noexcept {
  switch (s) {
    case CanBusState::kActive: return "error-active";
    case CanBusState::kWarning: return "error-warning";
    case CanBusState::kPassive: return "error-passive";
    case CanBusState::kBusOff: return "bus-off";
    case CanBusState::kDown: return "down";
  }
  return "unknown";
}

class CanBus {
 public:
  virtual ~CanBus() = default;
  // Errors: kExhausted (transmit queue full: retry later), kDisconnected, kIo, kStopped
  // (bus-off), kInvalidArgument (dlc > 8, id out of range).
  [[nodiscard]] virtual core::Status send(const CanFrame& frame) noexcept = 0;
  // Waits at most timeout_ns for a frame that passes the filters. kWouldBlock on none.
  [[nodiscard]] virtual core::Result<CanFrame> receive(core::Nanos timeout_ns) noexcept = 0;
  // Replaces the receive filters; an empty list receives everything. Start-up path.
  [[nodiscard]] virtual core::Status set_filters(std::span<const CanFilter> filters) = 0;
  [[nodiscard]] virtual CanBusState state() const noexcept = 0;
};

}  // namespace ge::hal
