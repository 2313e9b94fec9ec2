// SocketCanBus against a CAN controller's own state changes, in the kernel tier's VM. vcan
// has no controller state, but Debian's kernel has slcan (serial-line CAN, 6.1): its line
// discipline on a pseudo-terminal is a can-dev network device, and the far end of the pty
// plays the adapter. The adapter's state messages ("sb256256": bus-off, rx/tx error counters
// 256; "sp...": error-passive) go through can-dev's can_change_state() and can_bus_off(),
// the code paths a real controller's driver takes, which send the error frames CAN_RAW
// delivers. Skips where slcan or ptys are missing (outside the VM: no N_SLCAN, or no
// CAP_NET_ADMIN).

#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/tty.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>

#include "hal/linux/socketcan_bus.hpp"
#include "hal/linux/unique_fd.hpp"

namespace ge::hal::linux_hal {
namespace {

using core::ErrorCode;

constexpr core::Nanos kWait = 2 * core::kNanosPerSecond;

// A pty whose slave runs the slcan line discipline: a can-dev interface (slcanN), up.
class SlcanAdapter {
 public:
  // Empty when slcan cannot be attached (why in skip_reason()).
  bool attach() {
    master_.reset(::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC));
    if (!master_ || ::grantpt(master_.get()) != 0 || ::unlockpt(master_.get()) != 0) {
      return fail("no pseudo-terminals");
    }
    slave_.reset(::open(::ptsname(master_.get()), O_RDWR | O_NOCTTY | O_CLOEXEC));
    if (!slave_) return fail("cannot open the pty slave");
    int ldisc = N_SLCAN;
    if (::ioctl(slave_.get(), TIOCSETD, &ldisc) != 0) return fail("no slcan line discipline");
    char name[IFNAMSIZ] = {};
    if (::ioctl(slave_.get(), SIOCGIFNAME, name) != 0) return fail("slcan gave no interface");
    ifname_ = name;
    UniqueFd s(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0));
    ifreq ifr{};
    std::strncpy(ifr.ifr_name, name, IFNAMSIZ - 1);
    if (!s || ::ioctl(s.get(), SIOCGIFFLAGS, &ifr) != 0) return fail("SIOCGIFFLAGS failed");
    ifr.ifr_flags = static_cast<short>(ifr.ifr_flags | IFF_UP);
    if (::ioctl(s.get(), SIOCSIFFLAGS, &ifr) != 0) return fail("cannot bring the interface up");
    return true;
  }
  // What the adapter sends to the host (one slcan message, '\r' appended).
  void say(const std::string& message) const {
    const std::string line = message + "\r";
    ASSERT_EQ(::write(master_.get(), line.data(), line.size()), static_cast<ssize_t>(line.size()));
  }
  [[nodiscard]] const std::string& ifname() const { return ifname_; }
  [[nodiscard]] const std::string& skip_reason() const { return why_; }

 private:
  bool fail(const char* why) {
    why_ = std::string(why) + ": " + std::strerror(errno);
    return false;
  }
  UniqueFd master_;
  UniqueFd slave_;
  std::string ifname_;
  std::string why_;
};

// Receives until the bus reaches `want` or the wait is over (error frames move state()).
CanBusState receive_until(SocketCanBus& bus, CanBusState want) {
  for (int i = 0; i < 20 && bus.state() != want; ++i) (void)bus.receive(kWait / 20);
  return bus.state();
}

TEST(SocketCanOnSlcan, ControllerErrorPassiveAndBusOffReachTheDriverAsErrorFrames) {
  SlcanAdapter adapter;
  if (!adapter.attach()) GTEST_SKIP() << adapter.skip_reason() << " (the kernel tier loads slcan)";
  core::Result<SocketCanBus> bus = SocketCanBus::open(adapter.ifname());
  ASSERT_TRUE(bus.ok()) << bus.error().message;

  adapter.say("sp000128");  // error-passive: tx error counter 128
  EXPECT_EQ(receive_until(*bus, CanBusState::kPassive), CanBusState::kPassive);

  adapter.say("sb256256");  // bus-off: can-dev's can_bus_off(), carrier off
  EXPECT_EQ(receive_until(*bus, CanBusState::kBusOff), CanBusState::kBusOff);
  EXPECT_EQ(bus->counters().bus_off_events, 1u);
  CanFrame f;
  f.id = 0x10;
  f.dlc = 1;
  const core::Status refused = bus->send(f);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::kStopped);

  // The controller is back on the bus: its traffic tells the driver so.
  adapter.say("t1232AABB");  // standard frame 0x123, 2 bytes AA BB
  core::Result<CanFrame> r = bus->receive(kWait);
  for (int i = 0; i < 5 && !r.ok(); ++i) r = bus->receive(kWait);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->id, 0x123u);
  EXPECT_EQ(r->dlc, 2);
  EXPECT_EQ(r->data[0], 0xAA);
  EXPECT_EQ(bus->state(), CanBusState::kActive);
}

}  // namespace
}  // namespace ge::hal::linux_hal
