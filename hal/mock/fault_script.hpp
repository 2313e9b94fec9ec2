#pragma once
// Fault injection shared by every mock: faults are scheduled by call count, so a test says
// "the 3rd capture is lost" and gets exactly that, whatever the clock does.
//
// A mock owns one FaultScript per data-path call (see README.md for which) and asks it
// once per call, with on_call(), what to do with that call. Storage is a fixed array inside
// the object: scheduling and on_call() never touch the heap.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "host/core/clock.hpp"
#include "host/core/result.hpp"

namespace ge::hal::mock {

// What on_call() tells the mock to do with the current call. Precedence, applied by every
// mock: disconnected, then error, then drop; stuck and lag_ns combine with a delivery.
struct FaultAction {
  bool disconnected = false;                     // return kDisconnected
  core::ErrorCode error = core::ErrorCode::kOk;  // when not kOk: return this code
  bool drop = false;                             // the sample is lost: kWouldBlock
  bool stuck = false;                            // deliver the last delivered payload again
  core::Nanos lag_ns = 0;                        // stamp the delivery this much in the past
};

class FaultScript {
 public:
  // Faults scheduled and not yet finished; a test needing more is testing too much at once.
  static constexpr std::size_t kCapacity = 16;
  // A window length that never ends (the fault lasts until clear()).
  static constexpr std::uint64_t kForever = std::numeric_limits<std::uint64_t>::max();

  // Every schedule is relative to the calls made so far: `after` calls pass untouched, then
  // the fault hits the next `count` calls. Errors: kInvalidArgument (count 0, negative lag,
  // kOk as an error code), kExhausted (kCapacity faults already pending).
  [[nodiscard]] core::Status drop(std::uint64_t count = 1, std::uint64_t after = 0) noexcept;
  [[nodiscard]] core::Status delay(core::Nanos lag_ns, std::uint64_t count = 1,
                                   std::uint64_t after = 0) noexcept;
  [[nodiscard]] core::Status fail(core::ErrorCode code, std::uint64_t count = 1,
                                  std::uint64_t after = 0) noexcept;
  // Latched faults: from the call `after` calls from now, until unstick() / reconnect().
  // With after == 0 the latch is set at once and needs no slot, so it cannot fail.
  [[nodiscard]] core::Status stick(std::uint64_t after = 0) noexcept;
  [[nodiscard]] core::Status disconnect(std::uint64_t after = 0) noexcept;

  // Release a latch. A stick()/disconnect() still scheduled in the future stays scheduled.
  void unstick() noexcept { stuck_ = false; }
  void reconnect() noexcept { disconnected_ = false; }
  // Cancels every pending fault and both latches. The call count keeps running.
  void clear() noexcept;

  // Counts one call and says how the mock must answer it.
  [[nodiscard]] FaultAction on_call() noexcept;

  [[nodiscard]] std::uint64_t calls() const noexcept { return calls_; }
  [[nodiscard]] bool disconnected() const noexcept { return disconnected_; }
  [[nodiscard]] bool stuck() const noexcept { return stuck_; }
  [[nodiscard]] std::size_t pending() const noexcept { return size_; }

 private:
  enum class Kind : std::uint8_t { kDrop, kDelay, kError, kStick, kDisconnect };
  struct Entry {
    Kind kind = Kind::kDrop;
    std::uint64_t first_call = 0;  // absolute index of the first call hit
    std::uint64_t count = 0;       // calls hit, for the windowed kinds
    core::Nanos lag_ns = 0;
    core::ErrorCode code = core::ErrorCode::kOk;
  };

  [[nodiscard]] core::Status add(const Entry& e) noexcept;
  [[nodiscard]] std::uint64_t first_call_after(std::uint64_t after) const noexcept;

  // Kept in scheduling order, so among overlapping error windows the earliest scheduled wins.
  std::array<Entry, kCapacity> entries_{};
  std::size_t size_ = 0;
  std::uint64_t calls_ = 0;
  bool stuck_ = false;
  bool disconnected_ = false;
};

// The Error a mock returns for an injected fault (message names the mock's knob).
[[nodiscard]] core::Error injected_error(core::ErrorCode code) noexcept;
[[nodiscard]] core::Error injected_disconnect() noexcept;

}  // namespace ge::hal::mock
