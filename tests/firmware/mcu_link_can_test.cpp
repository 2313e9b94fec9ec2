// McuLink over CAN (proto/can_mapping.hpp) against the node logic behind firmware/core's
// CanByteLink, in lockstep: over a MockCanBus pair (hal/mock) and over two SocketCanBus
// ends joined by a socketpair (hal/linux, the driver a robot runs on can0).
#include <gtest/gtest.h>

#include <memory>

#include "firmware/core/can_link.hpp"
#include "firmware/core/node.hpp"
#include "firmware/virtual/sim_peripherals.hpp"
#include "hal/mcu/mcu_link.hpp"
#include "hal/mock/mock_can_bus.hpp"
#include "tests/linux/can_socketpair.hpp"

namespace ge::hal::mcu {
namespace {

using firmware::Side;

// The node's CAN controller, on a hal::CanBus end.
class HalCanPort final : public firmware::CanFramePort {
 public:
  explicit HalCanPort(CanBus& bus) noexcept : bus_(bus) {}
  [[nodiscard]] bool send(const proto::CanPayloadFrame& f) noexcept override {
    CanFrame c;
    c.id = f.id;
    c.dlc = f.dlc;
    c.data = f.data;
    return bus_.send(c).ok();
  }
  [[nodiscard]] bool receive(proto::CanPayloadFrame& f) noexcept override {
    auto r = bus_.receive(0);
    if (!r.ok()) return false;
    f.id = static_cast<std::uint16_t>(r->id);
    f.dlc = (r->extended || r->remote) ? std::uint8_t{0xFF} : r->dlc;
    f.data = r->data;
    return true;
  }

 private:
  CanBus& bus_;
};

struct MockBuses {
  explicit MockBuses(const core::Clock& clock) : pair(clock, 512) {}
  mock::MockCanBusPair pair;
  CanBus& host() { return pair.a; }
  CanBus& node() { return pair.b; }
};

struct SocketBuses {
  explicit SocketBuses(const core::Clock&) {}
  test::CanSocketPair pair;
  CanBus& host() { return pair.a; }
  CanBus& node() { return pair.b; }
};

template <typename Buses>
class McuLinkCanTest : public ::testing::Test {
 protected:
  McuLinkCanTest() {
    rangers_.set_distance_mm(0, 700);
    node_.start();
  }
  // Advances both clocks in 250 us steps for ms milliseconds; the node polls every step.
  void run_ms(int ms, bool host_services = true) {
    for (int i = 0; i < ms * 4; ++i) {
      clock_.advance(250 * core::kNanosPerMicro);
      mcu_clock_.advance_us(250);
      drive_.step(250e-6);
      node_.poll();
      if (host_services) link_.service();
    }
  }
  void connect() {
    ASSERT_TRUE(link_.begin_connect().ok());
    run_ms(5);
    ASSERT_TRUE(link_.connected());
  }

  core::ManualClock clock_;
  Buses buses_{clock_};
  McuLink link_{buses_.host(), clock_};
  HalCanPort node_port_{buses_.node()};
  firmware::CanByteLink node_link_{node_port_};
  firmware::sim::SimClock mcu_clock_;
  firmware::sim::SimRangers rangers_{mcu_clock_};
  firmware::sim::SimMpu6050 imu_;
  firmware::sim::SimDrive drive_;
  firmware::sim::SimInput estop_;
  firmware::Node node_{firmware::NodePeripherals{mcu_clock_, node_link_, rangers_, rangers_, imu_,
                                                 drive_, drive_, estop_},
                       firmware::BoardInfo{}};
};

using BusKinds = ::testing::Types<MockBuses, SocketBuses>;
TYPED_TEST_SUITE(McuLinkCanTest, BusKinds);

TYPED_TEST(McuLinkCanTest, AgreesVersionDrivesAndReadsEveryFace) {
  this->connect();
  ASSERT_TRUE(this->link_.motors().enable().ok());
  for (int i = 0; i < 50; ++i) {
    ASSERT_TRUE(this->link_.motors().set_velocity({250, -250}).ok());
    this->run_ms(10);
  }
  auto st = this->link_.motors().state();
  ASSERT_TRUE(st.ok());
  EXPECT_TRUE(st->enabled);
  EXPECT_NEAR(st->velocity_mm_s[0], 250, 25);
  EXPECT_NEAR(st->velocity_mm_s[1], -250, 25);
  std::array<RangeReading, 4> r{};
  ASSERT_TRUE(this->link_.ranges().read(r).ok());
  EXPECT_EQ(r[0].status, RangeStatus::kValid);
  EXPECT_NEAR(r[0].range_mm, 700, 2);
  ASSERT_TRUE(this->link_.imu().read().ok());
  // Multi-frame messages (Status: 5 frames, RangeReport: 7) arrived whole, none lost.
  ASSERT_TRUE(this->link_.mcu_status().has_value());
  EXPECT_EQ(this->link_.can_stats().out_of_order, 0u);
  EXPECT_EQ(this->link_.can_stats().bad_dlc, 0u);
  EXPECT_EQ(this->link_.mcu_status()->rejected_commands, 0);
  EXPECT_EQ(this->link_.mcu_status()->sequence_gaps, 0);
  EXPECT_EQ(this->node_link_.bridge().tx_failures(), 0u);
}

TYPED_TEST(McuLinkCanTest, TheNodeStopsTheRobotWhenHeartbeatsStopOnCan) {
  this->connect();
  ASSERT_TRUE(this->link_.motors().enable().ok());
  for (int i = 0; i < 40; ++i) {
    ASSERT_TRUE(this->link_.motors().set_velocity({400, 400}).ok());
    this->run_ms(10);
  }
  ASSERT_GT(this->drive_.speed_mm_s(Side::kLeft), 300.0);
  this->run_ms(110, false);
  EXPECT_EQ(this->node_.failsafe_state(), proto::FailsafeState::kCommLost);
  this->run_ms(400);
  EXPECT_LT(this->drive_.speed_mm_s(Side::kLeft), 25.0);
  // The host sees why, and must enable again before commands are taken.
  EXPECT_EQ(this->link_.motors().set_velocity({400, 400}).error().code, core::ErrorCode::kStopped);
}

TEST(McuLinkCanMockTest, AMessageWithALostFrameIsDroppedAndCountedNotMisread) {
  core::ManualClock clock;
  mock::MockCanBusPair buses(clock, 64);
  McuLink link(buses.a, clock);
  ASSERT_TRUE(link.begin_connect().ok());
  // The MCU's answer: Hello, then a Status whose frame 2 of 5 is lost on the bus.
  const proto::Hello hello{proto::kProtocolVersion, proto::kMinProtocolVersion,
                           static_cast<std::uint8_t>(proto::Role::kMcu), 4, 7};
  proto::Status status;
  status.rx_frames_ok = 1;
  std::array<proto::CanPayloadFrame, proto::kMaxCanFramesPerMessage> frames{};
  const auto inject = [&](std::size_t k, std::size_t skip) {
    for (std::size_t i = 0; i < k; ++i) {
      if (i == skip) continue;
      CanFrame c;
      c.id = frames[i].id;
      c.dlc = frames[i].dlc;
      c.data = frames[i].data;
      ASSERT_TRUE(buses.a.inject(c).ok());
    }
  };
  inject(proto::message_to_can(hello, frames), 99);
  inject(proto::message_to_can(status, frames), 2);
  link.service();
  EXPECT_FALSE(link.connected());  // no whole Status: no proof the MCU heard us
  EXPECT_FALSE(link.mcu_status().has_value());
  EXPECT_GE(link.can_stats().out_of_order, 1u);
  inject(proto::message_to_can(status, frames), 99);
  link.service();
  EXPECT_TRUE(link.connected());
}

}  // namespace
}  // namespace ge::hal::mcu
