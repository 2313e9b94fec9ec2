#include "hal/linux/gpiod_line.hpp"

#include <gpiod.h>

#include <cerrno>
#include <utility>

namespace ge::hal::linux_hal {

namespace {
using core::ErrorCode;
using core::make_error;
gpiod_line* as_line(void* p) {
  return static_cast<gpiod_line*>(p);
}
gpiod_chip* as_chip(void* p) {
  return static_cast<gpiod_chip*>(p);
}
}  // namespace

core::Result<GpiodLine> GpiodLine::open(const std::string& chip, unsigned offset, Mode mode,
                                        const char* consumer) {
  gpiod_chip* c = gpiod_chip_open_lookup(chip.c_str());
  if (c == nullptr) return make_error(ErrorCode::kDisconnected, "GPIO chip not found", errno);
  gpiod_line* l = gpiod_chip_get_line(c, offset);
  if (l == nullptr) {
    const int err = errno;
    gpiod_chip_close(c);
    return make_error(ErrorCode::kDisconnected, "GPIO line offset not on this chip", err);
  }
  const int rc = mode == Mode::kOutput ? gpiod_line_request_output(l, consumer, 0)
                                       : gpiod_line_request_both_edges_events(l, consumer);
  if (rc != 0) {
    const int err = errno;
    gpiod_chip_close(c);
    return make_error(ErrorCode::kIo, "GPIO line request failed (held by another program?)", err);
  }
  return GpiodLine(c, l, mode);
}

GpiodLine::GpiodLine(GpiodLine&& o) noexcept
    : chip_(std::exchange(o.chip_, nullptr)),
      line_(std::exchange(o.line_, nullptr)),
      mode_(o.mode_) {}

GpiodLine& GpiodLine::operator=(GpiodLine&& o) noexcept {
  if (this != &o) {
    if (chip_ != nullptr) gpiod_chip_close(as_chip(chip_));  // releases its lines
    chip_ = std::exchange(o.chip_, nullptr);
    line_ = std::exchange(o.line_, nullptr);
    mode_ = o.mode_;
  }
  return *this;
}

GpiodLine::~GpiodLine() {
  if (chip_ != nullptr) gpiod_chip_close(as_chip(chip_));
}

core::Status GpiodLine::set_value(bool high) noexcept {
  if (mode_ != Mode::kOutput) return make_error(ErrorCode::kNotSupported, "GPIO input line");
  if (gpiod_line_set_value(as_line(line_), high ? 1 : 0) != 0) {
    return make_error(errno == ENODEV ? ErrorCode::kDisconnected : ErrorCode::kIo,
                      "GPIO set_value failed", errno);
  }
  return {};
}

core::Result<bool> GpiodLine::get_value() noexcept {
  const int v = gpiod_line_get_value(as_line(line_));
  if (v < 0) {
    return make_error(errno == ENODEV ? ErrorCode::kDisconnected : ErrorCode::kIo,
                      "GPIO get_value failed", errno);
  }
  return v != 0;
}

core::Result<EdgeEvent> GpiodLine::read_edge(core::Nanos timeout_ns) noexcept {
  if (mode_ != Mode::kBothEdges) return make_error(ErrorCode::kNotSupported, "GPIO output line");
  const core::Nanos t = timeout_ns > 0 ? timeout_ns : 0;
  const timespec ts{static_cast<time_t>(t / core::kNanosPerSecond),
                    static_cast<long>(t % core::kNanosPerSecond)};
  const int w = gpiod_line_event_wait(as_line(line_), &ts);
  if (w < 0) return make_error(ErrorCode::kIo, "GPIO event wait failed", errno);
  if (w == 0) return make_error(ErrorCode::kWouldBlock, "no GPIO edge in time");
  gpiod_line_event ev{};
  if (gpiod_line_event_read(as_line(line_), &ev) != 0) {
    return make_error(ErrorCode::kIo, "GPIO event read failed", errno);
  }
  EdgeEvent e;
  e.edge = ev.event_type == GPIOD_LINE_EVENT_RISING_EDGE ? Edge::kRising : Edge::kFalling;
  e.stamp_ns = static_cast<core::Nanos>(ev.ts.tv_sec) * core::kNanosPerSecond + ev.ts.tv_nsec;
  return e;
}

}  // namespace ge::hal::linux_hal
