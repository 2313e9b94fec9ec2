// LinuxJoystick against the real joydev driver: a gamepad made with uinput, read back through
// /dev/input/js*. Runs in the kernel tier's VM (tests/kernel/, scripts/kernel-vm loads
// uinput and joydev); skips where /dev/uinput cannot be opened (never on a developer's
// machine: the test binary that holds it is only built for the VM).

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/input.h>
#include <linux/uinput.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <set>
#include <string>
#include <thread>

#include "hal/linux/linux_joystick.hpp"
#include "hal/linux/unique_fd.hpp"
#include "host/core/clock.hpp"

namespace ge::hal::linux_hal {
namespace {

using core::ErrorCode;
using ::testing::HasSubstr;

std::set<std::string> js_nodes() {
  std::set<std::string> nodes;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev/input", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("js", 0) == 0) nodes.insert(e.path().string());
  }
  return nodes;
}

// A uinput gamepad: two axes (ABS_X, ABS_Y in [-1000, 1000]) and two buttons.
class UinputGamepad {
 public:
  bool create() {
    fd_.reset(::open("/dev/uinput", O_WRONLY | O_NONBLOCK | O_CLOEXEC));
    if (!fd_) return false;
    const int f = fd_.get();
    bool ok = ::ioctl(f, UI_SET_EVBIT, EV_KEY) == 0 && ::ioctl(f, UI_SET_EVBIT, EV_ABS) == 0 &&
              ::ioctl(f, UI_SET_KEYBIT, BTN_SOUTH) == 0 && ::ioctl(f, UI_SET_KEYBIT, BTN_EAST) == 0;
    for (const int axis : {ABS_X, ABS_Y}) {
      uinput_abs_setup abs{};
      abs.code = static_cast<__u16>(axis);
      abs.absinfo.minimum = -1000;
      abs.absinfo.maximum = 1000;
      ok = ok && ::ioctl(f, UI_SET_ABSBIT, axis) == 0 && ::ioctl(f, UI_ABS_SETUP, &abs) == 0;
    }
    uinput_setup setup{};
    setup.id.bustype = BUS_VIRTUAL;
    setup.id.vendor = 0x1234;
    setup.id.product = 0x5678;
    std::strncpy(setup.name, "groundeye test gamepad", UINPUT_MAX_NAME_SIZE - 1);
    return ok && ::ioctl(f, UI_DEV_SETUP, &setup) == 0 && ::ioctl(f, UI_DEV_CREATE) == 0;
  }
  void destroy() {
    if (fd_) (void)::ioctl(fd_.get(), UI_DEV_DESTROY);
    fd_.reset();
  }
  ~UinputGamepad() { destroy(); }

  void emit(int type, int code, int value) const {
    input_event e{};
    e.type = static_cast<__u16>(type);
    e.code = static_cast<__u16>(code);
    e.value = value;
    ASSERT_EQ(::write(fd_.get(), &e, sizeof e), static_cast<ssize_t>(sizeof e));
  }
  void axis(int code, int value) const {
    emit(EV_ABS, code, value);
    emit(EV_SYN, SYN_REPORT, 0);
  }

 private:
  UniqueFd fd_;
};

// Wall-clock bound of the waits below. The VM is qemu TCG on a loaded two-core machine,
// where device creation and event delivery can take 20x what they take on an idle one; a
// passing run returns at the first poll that sees the result, so only a failure waits this.
constexpr auto kWait = std::chrono::seconds(30);

// The js node that appeared since `before` (udev-less: devtmpfs creates it), within kWait.
std::string wait_for_new_node(const std::set<std::string>& before) {
  const auto deadline = std::chrono::steady_clock::now() + kWait;
  while (std::chrono::steady_clock::now() < deadline) {
    for (const std::string& n : js_nodes()) {
      if (before.count(n) == 0) return n;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // device creation is async
  }
  return {};
}

// Reads until pred holds for the state, or the read fails with anything but kWouldBlock
// (kDisconnected once the pad is gone), or kWait passes.
template <typename Pred>
core::Result<JoystickState> read_until(LinuxJoystick& js, Pred pred) {
  const auto deadline = std::chrono::steady_clock::now() + kWait;
  core::Result<JoystickState> s = js.read();
  while (!(s.ok() && pred(*s)) && (s.ok() || s.error().code == ErrorCode::kWouldBlock) &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    s = js.read();
  }
  return s;
}

TEST(LinuxJoystickOnUinput, AGamepadIsReadThroughJoydevNormalisedAndReopenedAfterUnplug) {
  if (::access("/dev/uinput", W_OK) != 0) {
    GTEST_SKIP() << "no /dev/uinput (the kernel tier loads uinput and joydev)";
  }
  UinputGamepad pad;
  const std::set<std::string> before = js_nodes();
  ASSERT_TRUE(pad.create()) << "uinput device creation failed: " << std::strerror(errno);
  const std::string node = wait_for_new_node(before);
  ASSERT_FALSE(node.empty()) << "joydev made no /dev/input/js* node for the uinput gamepad";

  core::ManualClock clock(core::kNanosPerSecond);
  LinuxJoystick js(clock, {node, {100 * core::kNanosPerMilli, core::kNanosPerSecond}});
  ASSERT_TRUE(js.open().ok());
  EXPECT_STREQ(js.name(), "groundeye test gamepad");
  auto s = read_until(js, [](const JoystickState&) { return true; });
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->axis_count, 2);
  EXPECT_EQ(s->button_count, 2);
  EXPECT_GE(js.counters().init_events, 4u);  // joydev's JS_EVENT_INIT burst

  // joydev scales [-1000, 1000] to [-32767, 32767] (its default correction, flat 0).
  pad.axis(ABS_X, 500);
  s = read_until(js, [](const JoystickState& st) { return st.axes_q15[0] != 0; });
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s->axis(0), 0.5, 1.0 / 1000);
  pad.axis(ABS_Y, -1000);
  s = read_until(js, [](const JoystickState& st) { return st.axes_q15[1] != 0; });
  EXPECT_DOUBLE_EQ(s->axis(1), -1.0);
  pad.emit(EV_KEY, BTN_EAST, 1);
  pad.emit(EV_SYN, SYN_REPORT, 0);
  s = read_until(js, [](const JoystickState& st) { return st.button(1); });
  EXPECT_TRUE(s->button(1));

  // Unplugged: ENODEV -> kDisconnected; plugged again: reopened after the back-off.
  pad.destroy();
  s = read_until(js, [](const JoystickState&) { return false; });
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kDisconnected);
  EXPECT_EQ(js.counters().disconnects, 1u);
  const std::set<std::string> gone = js_nodes();
  ASSERT_TRUE(pad.create());
  const std::string again = wait_for_new_node(gone);
  ASSERT_EQ(again, node) << "the replugged gamepad got another node";
  EXPECT_THAT(js.read().error().message, HasSubstr("next reopen attempt in 100 ms"));
  clock.advance(100 * core::kNanosPerMilli);
  s = read_until(js, [](const JoystickState&) { return true; });
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_TRUE(s->connected);
  EXPECT_EQ(js.counters().reopens, 1u);
}

}  // namespace
}  // namespace ge::hal::linux_hal
