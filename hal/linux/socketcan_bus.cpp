#include "hal/linux/socketcan_bus.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>

#include <cerrno>
#include <cstring>

namespace ge::hal::linux_hal {

namespace {

using core::ErrorCode;
using core::make_error;

core::Nanos clock_ns(clockid_t id) noexcept {
  timespec ts{};
  ::clock_gettime(id, &ts);
  return static_cast<core::Nanos>(ts.tv_sec) * core::kNanosPerSecond + ts.tv_nsec;
}

timespec to_timespec(core::Nanos ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / core::kNanosPerSecond);
  ts.tv_nsec = static_cast<long>(ns % core::kNanosPerSecond);
  return ts;
}

core::Error os_error(ErrorCode code, const char* message, int err) noexcept {
  return make_error(code, message, err);
}

}  // namespace

core::Result<SocketCanBus> SocketCanBus::open(const std::string& interface) {
  if (interface.empty() || interface.size() >= IFNAMSIZ) {
    return make_error(ErrorCode::kInvalidArgument,
                      "CAN interface name is empty or longer than 15 characters");
  }
  UniqueFd fd(::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW));
  if (!fd) {
    return os_error(ErrorCode::kIo, "socket(PF_CAN, CAN_RAW) failed: is the can-raw module loaded?",
                    errno);
  }
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, interface.c_str(), interface.size() + 1);
  if (::ioctl(fd.get(), SIOCGIFINDEX, &ifr) < 0) {
    return os_error(ErrorCode::kDisconnected,
                    "no such CAN interface (check motors.can_interface and `ip link`)", errno);
  }
  // Every error class: bus-off, controller state changes and restarts move state().
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  if (::setsockopt(fd.get(), SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0) {
    return os_error(ErrorCode::kIo, "setsockopt(CAN_RAW_ERR_FILTER) failed", errno);
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd.get(), reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    return os_error(ErrorCode::kIo, "bind() to the CAN interface failed", errno);
  }
  SocketCanBus bus(std::move(fd));
  // An interface that is administratively down accepts the bind but not traffic.
  if ((::ioctl(bus.fd(), SIOCGIFFLAGS, &ifr) == 0) && (ifr.ifr_flags & IFF_UP) == 0) {
    bus.state_ = CanBusState::kDown;
  }
  return bus;
}

SocketCanBus::SocketCanBus(UniqueFd socket) noexcept : fd_(std::move(socket)) {
  const int flags = ::fcntl(fd_.get(), F_GETFL);
  if (flags >= 0) (void)::fcntl(fd_.get(), F_SETFL, flags | O_NONBLOCK);
  enable_timestamps();
}

void SocketCanBus::enable_timestamps() noexcept {
  // SO_TIMESTAMPNS works on CAN_RAW and AF_UNIX sockets alike; the kernel stamps the frame
  // when it arrives, so the stamp does not include our scheduling latency.
  const int on = 1;
  (void)::setsockopt(fd_.get(), SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
}

core::Status SocketCanBus::send(const CanFrame& frame) noexcept {
  if (frame.dlc > CAN_MAX_DLEN) {
    return make_error(ErrorCode::kInvalidArgument, "CAN frame dlc above 8");
  }
  if (frame.id > (frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK)) {
    return make_error(ErrorCode::kInvalidArgument, "CAN id beyond 11 (or 29 extended) bits");
  }
  if (state_ == CanBusState::kBusOff) {
    return make_error(ErrorCode::kStopped, "CAN controller is bus-off: waiting for a restart");
  }
  can_frame raw{};
  raw.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0U) | (frame.remote ? CAN_RTR_FLAG : 0U);
  raw.len = frame.dlc;
  std::memcpy(raw.data, frame.data.data(), CAN_MAX_DLEN);
  const ssize_t n = ::send(fd_.get(), &raw, sizeof raw, MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n == static_cast<ssize_t>(sizeof raw)) {
    ++counters_.tx_frames;
    if (state_ == CanBusState::kDown) state_ = CanBusState::kActive;
    return {};
  }
  const int err = n < 0 ? errno : EIO;
  switch (err) {
    case EAGAIN:
    case ENOBUFS:  // CAN_RAW reports a full qdisc / tx ring this way
      ++counters_.tx_queue_full;
      return os_error(ErrorCode::kExhausted, "CAN transmit queue full: retry later", err);
    case ENETDOWN:
      state_ = CanBusState::kDown;
      return os_error(ErrorCode::kDisconnected, "CAN interface is down (ip link set up)", err);
    case ENXIO:
    case ENODEV:
    case EPIPE:
    case ECONNRESET:
    case ENOTCONN:
      return os_error(ErrorCode::kDisconnected, "CAN interface or peer went away", err);
    default: return os_error(ErrorCode::kIo, "CAN send failed", err);
  }
}

void SocketCanBus::on_error_frame(std::uint32_t can_id,
                                  const std::array<std::uint8_t, 8>& data) noexcept {
  ++counters_.error_frames;
  if ((can_id & CAN_ERR_RESTARTED) != 0) {
    ++counters_.restarts;
    state_ = CanBusState::kActive;
  }
  if ((can_id & CAN_ERR_CRTL) != 0) {
    const std::uint8_t c = data[1];
    if ((c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0) {
      state_ = CanBusState::kPassive;
    } else if ((c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0) {
      state_ = CanBusState::kWarning;
    } else if ((c & CAN_ERR_CRTL_ACTIVE) != 0) {
      state_ = CanBusState::kActive;
    }
  }
  if ((can_id & CAN_ERR_BUSOFF) != 0) {
    ++counters_.bus_off_events;
    state_ = CanBusState::kBusOff;
  }
}

bool SocketCanBus::passes_filters(const CanFrame& frame) const noexcept {
  if (filter_count_ == 0) return true;
  for (std::size_t i = 0; i < filter_count_; ++i) {
    if (matches(filters_[i], frame)) return true;
  }
  return false;
}

core::Result<CanFrame> SocketCanBus::receive(core::Nanos timeout_ns) noexcept {
  const core::Nanos deadline = clock_ns(CLOCK_MONOTONIC) + (timeout_ns > 0 ? timeout_ns : 0);
  for (;;) {
    can_frame raw{};
    iovec iov{&raw, sizeof raw};
    alignas(cmsghdr) std::array<char, CMSG_SPACE(sizeof(timespec)) + 64> control{};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control.data();
    msg.msg_controllen = control.size();
    const ssize_t n = ::recvmsg(fd_.get(), &msg, MSG_DONTWAIT);
    if (n < 0) {
      const int err = errno;
      if (err == EINTR) continue;
      if (err != EAGAIN) {
        if (err == ENETDOWN) {
          state_ = CanBusState::kDown;
          return os_error(ErrorCode::kDisconnected, "CAN interface is down", err);
        }
        return os_error(ErrorCode::kIo, "CAN receive failed", err);
      }
      const core::Nanos left = deadline - clock_ns(CLOCK_MONOTONIC);
      if (left <= 0) return make_error(ErrorCode::kWouldBlock, "no CAN frame within the timeout");
      pollfd pfd{fd_.get(), POLLIN, 0};
      const timespec ts = to_timespec(left);
      const int r = ::ppoll(&pfd, 1, &ts, nullptr);
      if (r < 0 && errno != EINTR) return os_error(ErrorCode::kIo, "poll on CAN socket", errno);
      if (r > 0 && (pfd.revents & (POLLHUP | POLLERR)) != 0 && (pfd.revents & POLLIN) == 0) {
        return make_error(ErrorCode::kDisconnected, "CAN socket peer closed");
      }
      continue;
    }
    if (n == 0) return make_error(ErrorCode::kDisconnected, "CAN socket peer closed");
    if (n != static_cast<ssize_t>(sizeof raw) || raw.len > CAN_MAX_DLEN) {
      return make_error(ErrorCode::kBadData, "CAN packet is not a classic struct can_frame");
    }

    core::Nanos stamp = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMPNS) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        // The kernel stamps on CLOCK_REALTIME; move it onto CLOCK_MONOTONIC (the clock the
        // rest of the stack uses) through the offset between the two clocks right now.
        const core::Nanos real =
            static_cast<core::Nanos>(ts.tv_sec) * core::kNanosPerSecond + ts.tv_nsec;
        stamp = real + (clock_ns(CLOCK_MONOTONIC) - clock_ns(CLOCK_REALTIME));
      }
    }
    kernel_stamps_ = stamp != 0;
    if (stamp == 0) stamp = clock_ns(CLOCK_MONOTONIC);

    std::array<std::uint8_t, 8> data{};
    std::memcpy(data.data(), raw.data, CAN_MAX_DLEN);
    if ((raw.can_id & CAN_ERR_FLAG) != 0) {
      on_error_frame(raw.can_id & CAN_ERR_MASK, data);
      continue;
    }
    CanFrame frame;
    frame.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
    frame.remote = (raw.can_id & CAN_RTR_FLAG) != 0;
    frame.id = raw.can_id & (frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    frame.dlc = raw.len;
    frame.data = data;
    frame.stamp_ns = stamp;
    if (!passes_filters(frame)) {
      ++counters_.filtered_out;
      continue;
    }
    ++counters_.rx_frames;
    // Traffic on the bus after a bus-off means the controller is back even when the
    // restart error frame was missed.
    if (state_ == CanBusState::kBusOff || state_ == CanBusState::kDown) {
      state_ = CanBusState::kActive;
    }
    return frame;
  }
}

core::Status SocketCanBus::set_filters(std::span<const CanFilter> filters) {
  if (filters.size() > kMaxFilters) {
    return make_error(ErrorCode::kInvalidArgument, "more than 32 CAN filters");
  }
  std::array<can_filter, kMaxFilters> raw{};
  for (std::size_t i = 0; i < filters.size(); ++i) {
    const CanFilter& f = filters[i];
    raw[i].can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0U);
    raw[i].can_mask = f.mask | CAN_EFF_FLAG;  // extended flags must agree
    filters_[i] = f;
  }
  filter_count_ = filters.size();
  // No filter means "everything": the kernel's default single match-all filter.
  if (filters.empty()) {
    raw[0].can_id = 0;
    raw[0].can_mask = 0;
  }
  const socklen_t len =
      static_cast<socklen_t>(sizeof(can_filter) * (filters.empty() ? 1 : filters.size()));
  if (::setsockopt(fd_.get(), SOL_CAN_RAW, CAN_RAW_FILTER, raw.data(), len) < 0) {
    const int err = errno;
    // Not a CAN socket (a socketpair in the tests): the filters apply here only.
    if (err != ENOPROTOOPT && err != ENOTSOCK && err != EOPNOTSUPP && err != EINVAL) {
      return os_error(ErrorCode::kIo, "setsockopt(CAN_RAW_FILTER) failed", err);
    }
  }
  return {};
}

}  // namespace ge::hal::linux_hal
