#include "hal/linux/termios_serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>

#include "host/core/clock.hpp"

namespace ge::hal::linux_hal {

namespace {
using core::ErrorCode;
using core::make_error;

bool baud_constant(std::uint32_t baud, speed_t& out) noexcept {
  switch (baud) {
    case 1200: out = B1200; return true;
    case 2400: out = B2400; return true;
    case 4800: out = B4800; return true;
    case 9600: out = B9600; return true;
    case 19200: out = B19200; return true;
    case 38400: out = B38400; return true;
    case 57600: out = B57600; return true;
    case 115200: out = B115200; return true;
    case 230400: out = B230400; return true;
    case 460800: out = B460800; return true;
    case 921600: out = B921600; return true;
    case 1000000: out = B1000000; return true;
    case 2000000: out = B2000000; return true;
    case 4000000: out = B4000000; return true;
    default: return false;
  }
}

int poll_one(int fd, short events, core::Nanos timeout_ns, short& revents) noexcept {
  pollfd p{fd, events, 0};
  timespec ts{static_cast<time_t>(timeout_ns / core::kNanosPerSecond),
              static_cast<long>(timeout_ns % core::kNanosPerSecond)};
  const int r = ::ppoll(&p, 1, &ts, nullptr);
  revents = p.revents;
  return r;
}
}  // namespace

TermiosSerialPort::TermiosSerialPort(const core::Clock& clock, SerialConfig config)
    : clock_(clock), config_(std::move(config)) {}

core::Status TermiosSerialPort::open() noexcept {
  speed_t speed{};
  if (!baud_constant(config_.baud, speed)) {
    return make_error(ErrorCode::kInvalidArgument, "serial baud rate is not a standard rate");
  }
  last_open_attempt_ns_ = clock_.now_ns();
  const bool reopening = opened_once_;
  opened_once_ = true;
  UniqueFd fd(::open(config_.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
  if (!fd) {
    const int err = errno;
    return make_error(ErrorCode::kDisconnected,
                      err == EACCES
                          ? "serial port: permission denied (add the user to dialout)"
                          : "serial port: cannot open the device (unplugged? wrong path?)",
                      err);
  }
  termios t{};
  if (::tcgetattr(fd.get(), &t) != 0) {
    return make_error(ErrorCode::kIo, "serial port: not a terminal (tcgetattr failed)", errno);
  }
  ::cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB | PARENB);
  t.c_cc[VMIN] = 0;  // poll() does the waiting
  t.c_cc[VTIME] = 0;
  ::cfsetispeed(&t, speed);
  ::cfsetospeed(&t, speed);
  if (::tcsetattr(fd.get(), TCSANOW, &t) != 0) {
    return make_error(ErrorCode::kIo, "serial port: tcsetattr (raw mode, baud) failed", errno);
  }
  (void)::tcflush(fd.get(), TCIFLUSH);
  fd_ = std::move(fd);
  if (reopening) ++counters_.reconnects;
  return {};
}

core::Status TermiosSerialPort::ensure_open() noexcept {
  if (fd_) return {};
  if (opened_once_ && clock_.now_ns() - last_open_attempt_ns_ < config_.reopen_interval_ns) {
    return make_error(ErrorCode::kDisconnected, "serial port gone: waiting before reopening");
  }
  return open();
}

core::Error TermiosSerialPort::lost(int err) noexcept {
  fd_.reset();
  ++counters_.disconnects;
  last_open_attempt_ns_ = clock_.now_ns();
  return make_error(ErrorCode::kDisconnected, "serial port went away (unplugged?)", err);
}

core::Status TermiosSerialPort::write(std::span<const std::uint8_t> data) noexcept {
  if (const core::Status s = ensure_open(); !s.ok()) return s;
  const core::Nanos deadline = core::monotonic_now_ns() + config_.write_timeout_ns;
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd_.get(), data.data() + done, data.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      counters_.bytes_written += static_cast<std::uint64_t>(n);
      continue;
    }
    const int err = errno;
    if (n < 0 && err == EINTR) continue;
    if (n < 0 && err != EAGAIN) return lost(err);
    const core::Nanos left = deadline - core::monotonic_now_ns();
    if (left <= 0) return make_error(ErrorCode::kTimeout, "serial write did not drain in time");
    short revents = 0;
    if (poll_one(fd_.get(), POLLOUT, left, revents) > 0 && (revents & (POLLHUP | POLLERR)) != 0) {
      return lost(EIO);
    }
  }
  return {};
}

core::Result<std::size_t> TermiosSerialPort::read(std::span<std::uint8_t> buf,
                                                  core::Nanos timeout_ns) noexcept {
  if (buf.empty())
    return make_error(ErrorCode::kInvalidArgument, "serial read into an empty buffer");
  if (const core::Status s = ensure_open(); !s.ok()) return s.error();
  const core::Nanos deadline = core::monotonic_now_ns() + (timeout_ns > 0 ? timeout_ns : 0);
  for (;;) {
    const ssize_t n = ::read(fd_.get(), buf.data(), buf.size());
    if (n > 0) {
      counters_.bytes_read += static_cast<std::uint64_t>(n);
      return static_cast<std::size_t>(n);
    }
    const int err = errno;
    if (n < 0 && err == EINTR) continue;
    // EIO: the device (or pty master) is gone. With VMIN = 0 an empty live tty reads 0;
    // a hung-up line shows POLLHUP below.
    if (n < 0 && err != EAGAIN) return lost(err);
    const core::Nanos left = deadline - core::monotonic_now_ns();
    short revents = 0;
    const int r = poll_one(fd_.get(), POLLIN, left > 0 ? left : 0, revents);
    // Reached only with nothing left to read, so a hang-up (with or without POLLIN, which a
    // hung-up tty also reports) is the end of the line.
    if (r > 0 && (revents & (POLLHUP | POLLERR)) != 0) return lost(EIO);
    if (r > 0 && (revents & POLLIN) != 0) continue;
    if (left <= 0 || r == 0) return make_error(ErrorCode::kWouldBlock, "no serial bytes in time");
  }
}

void TermiosSerialPort::flush_input() noexcept {
  if (fd_) (void)::tcflush(fd_.get(), TCIFLUSH);
}

}  // namespace ge::hal::linux_hal
