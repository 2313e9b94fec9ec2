// LinuxJoystick against byte-level fakes: a pipe or a socketpair carrying struct js_event
// records, as joydev sends them (JS_EVENT_INIT burst first, then live events). The real
// joydev device (uinput gamepad -> /dev/input/js0) is exercised in the kernel tier's VM by
// LinuxJoystickOnUinput (tests/kernel/).

#include "hal/linux/linux_joystick.hpp"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/joystick.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <vector>

#include "host/core/clock.hpp"
#include "tests/support/alloc_guard.hpp"

namespace ge::hal::linux_hal {
namespace {

using core::ErrorCode;
using core::kNanosPerMilli;
using ::testing::HasSubstr;

std::vector<std::uint8_t> record(std::uint8_t type, std::uint8_t number, std::int16_t value,
                                 std::uint32_t time_ms = 0) {
  js_event e{};
  e.time = time_ms;
  e.value = value;
  e.type = type;
  e.number = number;
  std::vector<std::uint8_t> bytes(sizeof e);
  std::memcpy(bytes.data(), &e, sizeof e);
  return bytes;
}

void append(std::vector<std::uint8_t>& to, const std::vector<std::uint8_t>& more) {
  to.insert(to.end(), more.begin(), more.end());
}

struct PipeJoystick {
  core::ManualClock clock{5 * core::kNanosPerSecond};
  int write_fd = -1;
  std::unique_ptr<LinuxJoystick> js;

  PipeJoystick() {
    int fds[2];
    EXPECT_EQ(::pipe2(fds, O_CLOEXEC), 0);
    write_fd = fds[1];
    js = std::make_unique<LinuxJoystick>(clock, UniqueFd(fds[0]));
  }
  ~PipeJoystick() {
    if (write_fd >= 0) ::close(write_fd);
  }
  void send(const std::vector<std::uint8_t>& bytes) const {
    ASSERT_EQ(::write(write_fd, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  }
  void close_writer() {
    ::close(write_fd);
    write_fd = -1;
  }
};

TEST(LinuxJoystick, NothingReceivedYetWouldBlock) {
  PipeJoystick p;
  EXPECT_EQ(p.js->read().error().code, ErrorCode::kWouldBlock);
}

TEST(LinuxJoystick, TheInitBurstGivesTheStateThenLiveEventsChangeIt) {
  PipeJoystick p;
  std::vector<std::uint8_t> init;
  append(init, record(JS_EVENT_AXIS | JS_EVENT_INIT, 0, 0));
  append(init, record(JS_EVENT_AXIS | JS_EVENT_INIT, 1, -32767));
  append(init, record(JS_EVENT_BUTTON | JS_EVENT_INIT, 0, 0));
  append(init, record(JS_EVENT_BUTTON | JS_EVENT_INIT, 3, 1));
  p.send(init);
  auto s = p.js->read();
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_TRUE(s->connected);
  EXPECT_EQ(s->axis_count, 2);
  EXPECT_EQ(s->button_count, 4);
  EXPECT_DOUBLE_EQ(s->axis(1), -1.0);
  EXPECT_TRUE(s->button(3));
  EXPECT_EQ(s->stamp_ns, p.clock.now_ns());
  EXPECT_EQ(p.js->counters().init_events, 4u);

  p.clock.advance(20 * kNanosPerMilli);
  std::vector<std::uint8_t> live;
  append(live, record(JS_EVENT_AXIS, 0, 16384));
  append(live, record(JS_EVENT_BUTTON, 3, 0));
  p.send(live);
  s = p.js->read();
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s->axis(0), 0.5, 1e-4);
  EXPECT_FALSE(s->button(3));
  EXPECT_EQ(s->stamp_ns, p.clock.now_ns());

  p.clock.advance(20 * kNanosPerMilli);
  s = p.js->read();  // nothing new: same state, stamp of the last input
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->stamp_ns, p.clock.now_ns() - 20 * kNanosPerMilli);
  EXPECT_EQ(p.js->counters().events, 6u);
}

TEST(LinuxJoystick, MinusThirtyTwoThousandSevenHundredSixtyEightIsClampedToMinusOne) {
  PipeJoystick p;
  p.send(record(JS_EVENT_AXIS, 0, -32768));
  EXPECT_EQ(p.js->read()->axes_q15[0], -JoystickState::kAxisOne);
}

TEST(LinuxJoystick, ARecordSplitAcrossReadsIsReassembled) {
  PipeJoystick p;
  const std::vector<std::uint8_t> r = record(JS_EVENT_AXIS, 1, 1234);
  p.send({r.begin(), r.begin() + 3});
  EXPECT_EQ(p.js->read().error().code, ErrorCode::kWouldBlock);
  p.send({r.begin() + 3, r.end()});
  const auto s = p.js->read();
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->axes_q15[1], 1234);
}

TEST(LinuxJoystick, ManyEventsInOneReadAreAllTakenInAndTheLastWins) {
  PipeJoystick p;
  std::vector<std::uint8_t> burst;
  for (int i = 0; i < 300; ++i)
    append(burst, record(JS_EVENT_AXIS, 0, static_cast<std::int16_t>(i)));
  p.send(burst);
  const auto s = p.js->read();
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->axes_q15[0], 299);
  EXPECT_EQ(p.js->counters().events, 300u);
}

TEST(LinuxJoystick, EventsBeyondTheLimitsOrOfUnknownTypeAreCountedAndIgnored) {
  PipeJoystick p;
  std::vector<std::uint8_t> bytes;
  append(bytes, record(JS_EVENT_AXIS, JoystickState::kMaxAxes, 100));
  append(bytes, record(JS_EVENT_BUTTON, JoystickState::kMaxButtons, 1));
  append(bytes, record(0x40, 0, 1));
  p.send(bytes);
  EXPECT_EQ(p.js->read().error().code, ErrorCode::kWouldBlock);
  EXPECT_EQ(p.js->counters().ignored_events, 3u);
}

TEST(LinuxJoystick, TheWriterGoingAwayIsADisconnect) {
  PipeJoystick p;
  p.send(record(JS_EVENT_AXIS, 0, 5));
  ASSERT_TRUE(p.js->read().ok());
  p.close_writer();
  const auto s = p.js->read();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kDisconnected);
  EXPECT_THAT(s.error().message, HasSubstr("joystick went away"));
  EXPECT_EQ(p.js->counters().disconnects, 1u);
  EXPECT_EQ(p.js->read().error().code, ErrorCode::kDisconnected);  // no path: stays gone
}

TEST(LinuxJoystick, WorksOverASocketpairToo) {
  core::ManualClock clock;
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv), 0);
  LinuxJoystick js(clock, UniqueFd(sv[0]));
  const std::vector<std::uint8_t> r = record(JS_EVENT_BUTTON | JS_EVENT_INIT, 1, 1);
  ASSERT_EQ(::write(sv[1], r.data(), r.size()), 8);
  const auto s = js.read();
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s->button(1));
  ::close(sv[1]);
  EXPECT_EQ(js.read().error().code, ErrorCode::kDisconnected);
}

TEST(LinuxJoystick, AMissingNodeIsDisconnectedNamingThePathAndRetriedAfterTheBackOff) {
  core::ManualClock clock;
  LinuxJoystick js(clock, {"/nonexistent/js3", {100 * kNanosPerMilli, core::kNanosPerSecond}});
  const core::Status s = js.open();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kDisconnected);
  EXPECT_THAT(s.error().message, HasSubstr("/nonexistent/js3: no such joystick"));
  const auto waiting = js.read();
  EXPECT_EQ(waiting.error().code, ErrorCode::kDisconnected);
  EXPECT_THAT(waiting.error().message, HasSubstr("next reopen attempt in 100 ms"));
  EXPECT_EQ(js.backoff().failures(), 1u);
  clock.advance(100 * kNanosPerMilli);
  EXPECT_THAT(js.read().error().message, HasSubstr("no such joystick"));
  EXPECT_EQ(js.backoff().failures(), 2u);
}

TEST(LinuxJoystick, ReadAllocatesNothing) {
  PipeJoystick p;
  const std::vector<std::uint8_t> r = record(JS_EVENT_AXIS, 0, 77);
  p.send(r);
  ASSERT_TRUE(p.js->read().ok());
  test::expect_no_allocations(
      [&] {
        for (int i = 0; i < 500; ++i) {
          if (i % 5 == 0) p.send(r);
          (void)p.js->read();
        }
      },
      "LinuxJoystick::read");
}

TEST(LinuxJoystick, ANodeThatIsNoJoystickIsNotSupported) {
  core::ManualClock clock;
  LinuxJoystick js(clock, {"/dev/null", {}});
  const core::Status s = js.open();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kNotSupported);
  EXPECT_THAT(s.error().message, HasSubstr("/dev/null: not a joystick node"));
}

}  // namespace
}  // namespace ge::hal::linux_hal
