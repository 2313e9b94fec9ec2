#pragma once
// Two SocketCanBus ends joined by socketpair(AF_UNIX, SOCK_SEQPACKET): every packet is one
// struct can_frame, as on a CAN_RAW socket.

#include <sys/socket.h>

#include <utility>

#include "hal/linux/socketcan_bus.hpp"

namespace ge::test {

struct CanSocketPair {
  CanSocketPair() : CanSocketPair(make()) {}
  hal::linux_hal::SocketCanBus a;
  hal::linux_hal::SocketCanBus b;

 private:
  using Fds = std::pair<hal::linux_hal::UniqueFd, hal::linux_hal::UniqueFd>;
  explicit CanSocketPair(Fds fds) : a(std::move(fds.first)), b(std::move(fds.second)) {}
  static Fds make() {
    int sv[2] = {-1, -1};
    if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sv) != 0) return {};
    return {hal::linux_hal::UniqueFd(sv[0]), hal::linux_hal::UniqueFd(sv[1])};
  }
};

}  // namespace ge::test
