#include "hal/linux/linux_joystick.hpp"

#include <fcntl.h>
#include <linux/joystick.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace ge::hal::linux_hal {

namespace {

using core::ErrorCode;
using core::make_error;

static_assert(sizeof(js_event) == 8, "js_event is 8 bytes in the kernel ABI");

bool is_gone(int err) noexcept {
  return err == ENODEV || err == EIO || err == ENXIO;
}

}  // namespace

LinuxJoystick::LinuxJoystick(const core::Clock& clock, LinuxJoystickConfig config)
    : clock_(clock), config_(std::move(config)), backoff_(clock, config_.reopen) {}

LinuxJoystick::LinuxJoystick(const core::Clock& clock, UniqueFd fd)
    : clock_(clock), config_{"", {}}, fd_(std::move(fd)), backoff_(clock, config_.reopen) {
  if (fd_) {
    const int flags = ::fcntl(fd_.get(), F_GETFL);
    if (flags >= 0) (void)::fcntl(fd_.get(), F_SETFL, flags | O_NONBLOCK);
    state_.connected = true;
  }
}

core::Status LinuxJoystick::open() {
  return open_device();
}

core::Status LinuxJoystick::open_device() noexcept {
  const core::Status s = try_open();
  if (!s.ok()) backoff_.failed();
  return s;
}

core::Status LinuxJoystick::try_open() noexcept {
  const char* path = config_.device.c_str();
  if (config_.device.empty()) {
    return make_error(ErrorCode::kDisconnected,
                      "joystick descriptor closed (made from a descriptor: cannot reopen)");
  }
  UniqueFd fd(::open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC));
  if (!fd) {
    const int err = errno;
    if (err == ENOENT || err == ENODEV || err == ENXIO) {
      std::snprintf(message_.data(), message_.size(),
                    "%s: no such joystick (unplugged, or wrong joystick.device? joysticks are "
                    "/dev/input/js*; load joydev if there are none)",
                    path);
    } else if (err == EACCES || err == EPERM) {
      std::snprintf(message_.data(), message_.size(),
                    "%s: permission denied (add the user to the 'input' group)", path);
    } else {
      std::snprintf(message_.data(), message_.size(), "%s: cannot open: %s", path,
                    std::strerror(err));
      return make_error(ErrorCode::kIo, message_.data(), err);
    }
    return make_error(ErrorCode::kDisconnected, message_.data(), err);
  }
  std::uint8_t axes = 0;
  std::uint8_t buttons = 0;
  if (::ioctl(fd.get(), JSIOCGAXES, &axes) != 0 ||
      ::ioctl(fd.get(), JSIOCGBUTTONS, &buttons) != 0) {
    const int err = errno;
    std::snprintf(message_.data(), message_.size(),
                  "%s: not a joystick node (JSIOCGAXES: %s); joysticks are /dev/input/js*", path,
                  std::strerror(err));
    return make_error(ErrorCode::kNotSupported, message_.data(), err);
  }
  name_.fill('\0');
  if (::ioctl(fd.get(), JSIOCGNAME(name_.size() - 1), name_.data()) < 0) name_[0] = '\0';
  fd_ = std::move(fd);
  state_ = {};
  state_.axis_count =
      static_cast<std::uint8_t>(std::min<std::size_t>(axes, JoystickState::kMaxAxes));
  state_.button_count =
      static_cast<std::uint8_t>(std::min<std::size_t>(buttons, JoystickState::kMaxButtons));
  state_.connected = true;
  have_state_ = false;  // the kernel's JS_EVENT_INIT burst gives the state
  partial_size_ = 0;
  backoff_.succeeded();
  if (was_lost_) {
    ++counters_.reopens;
    was_lost_ = false;
  }
  return {};
}

core::Error LinuxJoystick::lost(int err) noexcept {
  fd_.reset();
  ++counters_.disconnects;
  was_lost_ = true;
  state_.connected = false;
  have_state_ = false;
  partial_size_ = 0;
  backoff_.failed();  // the first reopen waits the initial back-off
  const char* path = config_.device.empty() ? "joystick descriptor" : config_.device.c_str();
  std::snprintf(message_.data(), message_.size(), "%s: joystick went away (%s); reopening", path,
                err != 0 ? std::strerror(err) : "end of file");
  return make_error(ErrorCode::kDisconnected, message_.data(), err);
}

void LinuxJoystick::apply(const std::uint8_t* record) noexcept {
  js_event e{};
  std::memcpy(&e, record, sizeof e);
  const std::uint8_t type = e.type & static_cast<std::uint8_t>(~JS_EVENT_INIT);
  if ((e.type & JS_EVENT_INIT) != 0) ++counters_.init_events;
  if (type == JS_EVENT_AXIS && e.number < JoystickState::kMaxAxes) {
    state_.axes_q15[e.number] =
        static_cast<std::int16_t>(std::max<int>(e.value, -JoystickState::kAxisOne));
    state_.axis_count =
        std::max<std::uint8_t>(state_.axis_count, static_cast<std::uint8_t>(e.number + 1));
  } else if (type == JS_EVENT_BUTTON && e.number < JoystickState::kMaxButtons) {
    const std::uint32_t bit = 1u << e.number;
    state_.buttons = e.value != 0 ? (state_.buttons | bit) : (state_.buttons & ~bit);
    state_.button_count =
        std::max<std::uint8_t>(state_.button_count, static_cast<std::uint8_t>(e.number + 1));
  } else {
    ++counters_.ignored_events;
    return;
  }
  ++counters_.events;
  have_state_ = true;
}

core::Result<JoystickState> LinuxJoystick::read() noexcept {
  if (!fd_) {
    if (config_.device.empty()) {
      return make_error(ErrorCode::kDisconnected,
                        was_lost_ ? message_.data() : "joystick: no descriptor");
    }
    if (!backoff_.may_attempt()) {
      std::snprintf(message_.data(), message_.size(),
                    "%s: joystick not available; next reopen attempt in %lld ms",
                    config_.device.c_str(),
                    static_cast<long long>((backoff_.next_attempt_ns() - clock_.now_ns()) /
                                           core::kNanosPerMilli));
      return make_error(ErrorCode::kDisconnected, message_.data());
    }
    if (const core::Status s = open_device(); !s.ok()) return s.error();
  }
  bool changed = false;
  std::array<std::uint8_t, 64 * sizeof(js_event)> chunk{};
  for (;;) {
    const ssize_t n = ::read(fd_.get(), chunk.data(), chunk.size());
    if (n < 0) {
      const int err = errno;
      if (err == EINTR) continue;
      if (err == EAGAIN || err == EWOULDBLOCK) break;
      if (is_gone(err)) return lost(err);
      std::snprintf(message_.data(), message_.size(), "%s: read: %s",
                    config_.device.empty() ? "joystick descriptor" : config_.device.c_str(),
                    std::strerror(err));
      return make_error(ErrorCode::kIo, message_.data(), err);
    }
    if (n == 0) return lost(0);  // end of file: the writer (or the device) is gone
    std::size_t pos = 0;
    const auto got = static_cast<std::size_t>(n);
    if (partial_size_ > 0) {
      const std::size_t take = std::min(sizeof(js_event) - partial_size_, got);
      std::memcpy(partial_.data() + partial_size_, chunk.data(), take);
      partial_size_ += take;
      pos = take;
      if (partial_size_ == sizeof(js_event)) {
        apply(partial_.data());
        partial_size_ = 0;
        changed = true;
      }
    }
    for (; pos + sizeof(js_event) <= got; pos += sizeof(js_event)) {
      apply(chunk.data() + pos);
      changed = true;
    }
    if (pos < got) {
      partial_size_ = got - pos;
      std::memcpy(partial_.data(), chunk.data() + pos, partial_size_);
    }
    if (got < chunk.size()) break;  // drained (a short read means nothing more queued)
  }
  if (changed) state_.stamp_ns = clock_.now_ns();
  if (!have_state_) {
    return make_error(ErrorCode::kWouldBlock, "joystick: no input received yet");
  }
  return state_;
}

}  // namespace ge::hal::linux_hal
