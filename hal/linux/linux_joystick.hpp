#pragma once
// LinuxJoystick: hal::Joystick on the Linux joystick API (joydev, /dev/input/jsN,
// Documentation/input/joydev/joystick-api.rst): non-blocking reads of struct js_event
// records (8 bytes: time ms, value, type, number).
//
// After open the kernel first sends one JS_EVENT_INIT-flagged event per axis and button
// (the current state); read() applies init and live events alike and answers kWouldBlock
// until the first event has arrived. Axis values are already [-32767, 32767] (Q15; -32768
// is clamped). Events for axes >= kMaxAxes or buttons >= kMaxButtons are counted and
// ignored. A record split across reads (possible on a pipe, never from joydev) is
// reassembled. The stamp of a state is the injected clock at the read() that took in its
// newest event: js_event.time is jiffies-based milliseconds, not CLOCK_MONOTONIC.
//
// ENODEV / EIO / end of file (the device vanished; for a pipe: the writer closed) close the
// descriptor and give kDisconnected; later read()s reopen the configured path at most as
// often as the back-off allows (ReconnectBackoff on the injected clock), counted in
// reopens. A joystick made from a descriptor (tests: a pipe or socketpair carrying js_event
// records) has no path and stays disconnected. Not thread-safe.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "hal/joystick.hpp"
#include "hal/linux/reconnect_backoff.hpp"
#include "hal/linux/unique_fd.hpp"
#include "host/core/clock.hpp"

namespace ge::hal::linux_hal {

struct LinuxJoystickConfig {
  std::string device = "/dev/input/js0";
  BackoffConfig reopen;
};

struct LinuxJoystickCounters {
  std::uint64_t events = 0;          // applied, init events included
  std::uint64_t init_events = 0;     // flagged JS_EVENT_INIT
  std::uint64_t ignored_events = 0;  // unknown type, or an axis/button beyond the limits
  std::uint64_t disconnects = 0;
  std::uint64_t reopens = 0;
};

class LinuxJoystick final : public Joystick {
 public:
  LinuxJoystick(const core::Clock& clock, LinuxJoystickConfig config);
  // On an open descriptor carrying js_event records (made non-blocking here); no reopen.
  LinuxJoystick(const core::Clock& clock, UniqueFd fd);
  LinuxJoystick(const LinuxJoystick&) = delete;
  LinuxJoystick& operator=(const LinuxJoystick&) = delete;

  // Opens the device and reads its axis/button counts and name (JSIOCGAXES, JSIOCGBUTTONS,
  // JSIOCGNAME); no allocation. Errors: kDisconnected (no such node, or permission: the
  // message names the path and says what to do), kNotSupported (not a joystick node), kIo.
  // read() calls it itself after a disconnect, as the back-off allows.
  [[nodiscard]] core::Status open();

  [[nodiscard]] core::Result<JoystickState> read() noexcept override;

  // The device's name (JSIOCGNAME), "" before open() or for a descriptor that is no device.
  [[nodiscard]] const char* name() const noexcept { return name_.data(); }
  [[nodiscard]] const LinuxJoystickCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const ReconnectBackoff& backoff() const noexcept { return backoff_; }
  [[nodiscard]] bool is_open() const noexcept { return fd_.valid(); }

 private:
  [[nodiscard]] core::Status open_device() noexcept;  // try_open(), failures back off
  [[nodiscard]] core::Status try_open() noexcept;
  [[nodiscard]] core::Error lost(int err) noexcept;
  void apply(const std::uint8_t* record) noexcept;

  const core::Clock& clock_;
  LinuxJoystickConfig config_;
  UniqueFd fd_;
  ReconnectBackoff backoff_;
  JoystickState state_{};
  bool have_state_ = false;
  bool was_lost_ = false;
  std::array<std::uint8_t, 8> partial_{};  // bytes of a record split across reads
  std::size_t partial_size_ = 0;
  std::array<char, 128> name_{};  // fixed: read() reopens without allocating
  LinuxJoystickCounters counters_;
  std::array<char, 256> message_{};
};

}  // namespace ge::hal::linux_hal
