// ge_virtual_mcu: firmware/core's Node on simulated peripherals, talking the real protocol
// over a serial tty (a pseudo-terminal) in real time: the hardware-in-the-loop bench in
// software. The host side connects its MCU link driver to the pty's other end.
//
//   ge_virtual_mcu --tty /dev/pts/N [--seconds S]   use an existing tty (e.g. a pty slave)
//   ge_virtual_mcu [--seconds S]                    open a pty, print "pty /dev/pts/N"
//
// The world: the robot stands level, pitch 0.05 rad; rangers see 500 mm, 1200 mm, nothing,
// 2500 mm; motors follow the first-order model of SimDrive. Exits on hang-up or after S s.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include "firmware/core/node.hpp"
#include "firmware/virtual/sim_peripherals.hpp"

namespace {

std::uint64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000u +
         static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

void make_raw(int fd) {
  termios t{};
  if (tcgetattr(fd, &t) == 0) {
    cfmakeraw(&t);
    tcsetattr(fd, TCSANOW, &t);
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ge::firmware;
  const char* tty = nullptr;
  double seconds = 0.0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--tty") == 0 && i + 1 < argc) {
      tty = argv[++i];
    } else if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: %s [--tty PATH] [--seconds S]\n", argv[0]);
      return 2;
    }
  }
  int fd = -1;
  int keep_slave = -1;
  if (tty != nullptr) {
    fd = ::open(tty, O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd < 0) {
      std::fprintf(stderr, "ge_virtual_mcu: cannot open %s: %s\n", tty, std::strerror(errno));
      return 1;
    }
  } else {
    char name[128] = {};
    if (openpty(&fd, &keep_slave, name, nullptr, nullptr) != 0) {
      std::fprintf(stderr, "ge_virtual_mcu: openpty failed: %s\n", std::strerror(errno));
      return 1;
    }
    make_raw(keep_slave);
    fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
    std::printf("pty %s\n", name);
    std::fflush(stdout);
  }
  make_raw(fd);

  sim::SimClock clock;
  sim::SimByteLink link;
  sim::SimRangers rangers(clock);
  sim::SimMpu6050 imu;
  sim::SimDrive drive;
  sim::SimInput estop;
  rangers.set_distance_mm(0, 500);
  rangers.set_distance_mm(1, 1200);
  rangers.set_distance_mm(2, 0);
  rangers.set_distance_mm(3, 2500);
  BoardInfo board;
  board.build_id = 0x5649'5254;  // "VIRT"
  board.reset_cause = ge::proto::ResetCause::kPowerOn;
  Node node(NodePeripherals{clock, link, rangers, rangers, imu, drive, drive, estop}, board);

  const std::uint64_t t0 = monotonic_us();
  clock.set_us(0);
  node.start();
  std::uint64_t last_us = 0;
  for (;;) {
    const std::uint64_t now = monotonic_us() - t0;
    if (seconds > 0 && static_cast<double>(now) > seconds * 1e6) break;
    const double dt = static_cast<double>(now - last_us) * 1e-6;
    last_us = now;
    drive.step(dt);
    imu.set_state(0.0, 0.05, 0.0, 0.0, 0.0);
    clock.set_us(static_cast<std::uint32_t>(now));

    std::uint8_t buf[512];
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n > 0) {
      (void)link.push_rx(std::span<const std::uint8_t>(buf, static_cast<std::size_t>(n)));
    } else if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK)) {
      if (keep_slave < 0) break;  // hang-up of the far end
    }
    node.poll();
    const std::size_t out = link.take_tx(buf);
    std::size_t done = 0;
    while (done < out) {
      const ssize_t w = ::write(fd, buf + done, out - done);
      if (w > 0) {
        done += static_cast<std::size_t>(w);
      } else if (errno == EAGAIN || errno == EWOULDBLOCK) {
        pollfd p{fd, POLLOUT, 0};
        ::poll(&p, 1, 5);
      } else {
        return 0;
      }
    }
    // The MCU main loop period: 200 us keeps the 1 kHz loop's catch-up to one or two ticks.
    timespec nap{0, 200'000};
    nanosleep(&nap, nullptr);
  }
  ::close(fd);
  if (keep_slave >= 0) ::close(keep_slave);
  return 0;
}
