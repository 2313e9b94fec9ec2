// ZlacMotorController and ModbusRtuLink against a real libmodbus RTU server with a
// ZLAC8015D-like register map, over pseudo-terminals (fake_zlac_server.hpp).

#include "hal/linux/zlac_motor_controller.hpp"

#include <gtest/gtest.h>
#include <modbus.h>

#include <array>
#include <cstring>

#include "hal/linux/zlac8015d_registers.hpp"
#include "tests/linux/fake_zlac_server.hpp"

namespace ge::hal::linux_hal {
namespace {

using core::ErrorCode;
namespace z = ge::hal::zlac;

class ZlacOverModbus : public ::testing::Test {
 protected:
  ZlacOverModbus() : link_(clock_, link_config()), ctl_(link_, clock_, ZlacConfig{}) {}
  ModbusRtuConfig link_config() {
    ModbusRtuConfig c;
    c.device = server_.device_path();
    c.baud = 115200;
    c.slave_id = 1;
    // libmodbus waits in real time, and every reply crosses two ptys and the server's relay
    // thread. 40 ms (and 300 ms, under stress) was less than a loaded machine can stall those
    // threads: a late reply became a spurious time-out and retry (wrong counts) or, three in
    // a row, a failed call. A reply the relay drops on purpose costs one whole time-out, so
    // the test of many lost replies runs on a link of its own (see below).
    c.response_timeout_ns = core::kNanosPerSecond;
    c.retries = 2;
    return c;
  }
  void SetUp() override {
    ASSERT_TRUE(server_.ok()) << "could not start the libmodbus server on a pty";
    const core::Status s = ctl_.enable();
    ASSERT_TRUE(s.ok()) << s.error().message;
  }

  test::FakeZlacServer server_;
  core::ManualClock clock_{1};
  ModbusRtuLink link_;
  ZlacMotorController ctl_;
};

TEST_F(ZlacOverModbus, EnableSelectsVelocityModeSetsRampTimesAndEnables) {
  EXPECT_EQ(server_.reg(z::kRegControlMode), z::kModeVelocity);
  EXPECT_EQ(server_.reg(z::kRegControlWord), z::kCmdEnable);
  EXPECT_TRUE(server_.enabled());
  // 1000 mm/s^2 on an 82.5 mm wheel = 115.7 rpm/s: 3000 rpm in 25.9 s; decel twice as fast.
  EXPECT_EQ(server_.reg(z::kRegAccelTimeLeft), 25918);
  EXPECT_EQ(server_.reg(z::kRegAccelTimeLeft + 1), 25918);
  EXPECT_EQ(server_.reg(z::kRegAccelTimeLeft + 2), 12959);
  EXPECT_EQ(server_.reg(z::kRegAccelTimeLeft + 3), 12959);
}

TEST_F(ZlacOverModbus, VelocityIsTargetRpmAndComesBackFromTheActualSpeedRegisters) {
  // 100 rpm on an 82.5 mm wheel = 863.9 mm/s; limit is 500 mm/s, so ask for 432 (50 rpm).
  ASSERT_TRUE(ctl_.set_velocity({432, 432}).ok());
  EXPECT_EQ(z::as_signed(server_.reg(z::kRegTargetSpeedLeft)), 50);
  EXPECT_EQ(z::as_signed(server_.reg(z::kRegTargetSpeedLeft + 1)), -50);  // mirrored motor
  core::Result<MotorState> st = ctl_.state();
  ASSERT_TRUE(st.ok()) << st.error().message;
  EXPECT_NEAR(st->velocity_mm_s[0], 432, 1);
  EXPECT_NEAR(st->velocity_mm_s[1], 432, 1);
  EXPECT_TRUE(st->enabled);
}

TEST_F(ZlacOverModbus, CommandsAreClampedToTheSpeedLimit) {
  ASSERT_TRUE(ctl_.set_velocity({5000, -5000}).ok());
  EXPECT_EQ(z::as_signed(server_.reg(z::kRegTargetSpeedLeft)), 58);  // 500 mm/s = 57.9 rpm
  EXPECT_EQ(z::as_signed(server_.reg(z::kRegTargetSpeedLeft + 1)), 58);
}

TEST_F(ZlacOverModbus, ALostReplyIsRetriedAndThenATimeout) {
  server_.drop_replies(1);
  EXPECT_TRUE(ctl_.set_velocity({100, 100}).ok());  // the retry gets through
  EXPECT_EQ(link_.counters().timeouts, 1u);
  EXPECT_EQ(link_.counters().retries, 1u);

  // Every reply lost: 1 try + 2 retries, then kTimeout. On a second link to the same port
  // with a short time-out: no reply comes at all, so its length cannot change the outcome,
  // and the test does not wait out three of the fixture's long ones.
  ModbusRtuConfig quick_config = link_config();
  quick_config.response_timeout_ns = 50 * core::kNanosPerMilli;
  ModbusRtuLink quick(clock_, quick_config);
  server_.drop_replies(100);
  const std::array<std::uint16_t, 2> rpm{0, 0};
  const core::Status s = quick.write_registers(z::kRegTargetSpeedLeft, rpm);
  EXPECT_EQ(s.error().code, ErrorCode::kTimeout);
  EXPECT_NE(std::strstr(s.error().message, "did not answer"), nullptr) << s.error().message;
  EXPECT_EQ(quick.counters().timeouts, 3u);
  EXPECT_EQ(quick.counters().retries, 2u);
}

TEST_F(ZlacOverModbus, ACommandThatFailsCommandsAStop) {
  // Corrupt replies (3 for the command, 3 for the stop): fails at once, no time-out to wait.
  server_.corrupt_replies(6);
  const core::Status s = ctl_.set_velocity({100, 100});
  EXPECT_EQ(s.error().code, ErrorCode::kBadData);
  EXPECT_EQ(ctl_.counters().stops_commanded, 1u);
}

TEST_F(ZlacOverModbus, ACorruptReplyIsACrcErrorRetriedOrReported) {
  server_.corrupt_replies(1);
  core::Result<MotorState> st = ctl_.state();
  EXPECT_TRUE(st.ok());
  EXPECT_EQ(link_.counters().crc_errors, 1u);
  server_.corrupt_replies(3);
  st = ctl_.state();
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, ErrorCode::kBadData);
  EXPECT_NE(std::strstr(st.error().message, "corrupt"), nullptr) << st.error().message;
  EXPECT_EQ(link_.counters().crc_errors, 4u);
}

TEST_F(ZlacOverModbus, AModbusExceptionIsADeviceFaultNamedAndNotRetried) {
  server_.fail_next(MODBUS_EXCEPTION_SLAVE_OR_SERVER_FAILURE);
  const core::Status s = ctl_.set_velocity({100, 100});
  EXPECT_EQ(s.error().code, ErrorCode::kDeviceFault);
  EXPECT_NE(std::strstr(s.error().message, "slave device failure"), nullptr) << s.error().message;
  EXPECT_EQ(link_.counters().exceptions, 1u);
  EXPECT_EQ(link_.counters().retries, 0u);
  EXPECT_TRUE(ctl_.set_velocity({100, 100}).ok());
}

TEST_F(ZlacOverModbus, AFaultCodeStopsBothMotorsUntilClearedAndReEnabled) {
  ASSERT_TRUE(ctl_.set_velocity({300, 300}).ok());
  server_.set_fault(0, z::kFaultOverCurrent);
  core::Result<MotorState> st = ctl_.state();
  ASSERT_TRUE(st.ok());
  EXPECT_EQ(st->faults[0], kMotorFaultOverCurrent);
  EXPECT_EQ(st->raw_fault[0], z::kFaultOverCurrent);
  EXPECT_EQ(server_.reg(z::kRegTargetSpeedLeft + 1), 0);  // both sides told to stop
  EXPECT_EQ(ctl_.counters().fault_reports, 1u);
  EXPECT_EQ(ctl_.set_velocity({300, 300}).error().code, ErrorCode::kDeviceFault);

  ASSERT_TRUE(ctl_.clear_faults().ok());
  ASSERT_TRUE(ctl_.enable().ok());
  EXPECT_TRUE(ctl_.set_velocity({300, 300}).ok());
  EXPECT_NE(server_.reg(z::kRegTargetSpeedLeft), 0);
}

TEST_F(ZlacOverModbus, EstopLatchesUntilEnable) {
  ASSERT_TRUE(ctl_.estop().ok());
  EXPECT_EQ(server_.reg(z::kRegControlWord), z::kCmdEstop);
  EXPECT_FALSE(server_.enabled());
  EXPECT_EQ(ctl_.set_velocity({100, 100}).error().code, ErrorCode::kStopped);
  ASSERT_TRUE(ctl_.enable().ok());
  EXPECT_TRUE(ctl_.set_velocity({100, 100}).ok());
}

TEST_F(ZlacOverModbus, AnUnpluggedPortIsDisconnectedAndReopenedWithBackOff) {
  server_.unplug();
  core::Status s = ctl_.set_velocity({100, 100});
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(s.error().code == ErrorCode::kDisconnected || s.error().code == ErrorCode::kTimeout)
      << s.error().message;
  // Until the port exists again, every call fails fast and names the problem.
  s = ctl_.set_velocity({100, 100});
  EXPECT_FALSE(s.ok());
  server_.replug();
  clock_.advance(core::kNanosPerSecond);  // past the reopen back-off
  s = ctl_.set_velocity({100, 100});
  if (!s.ok()) {  // the first call after the back-off may find the old descriptor closed
    clock_.advance(core::kNanosPerSecond);
    s = ctl_.set_velocity({100, 100});
  }
  EXPECT_TRUE(s.ok()) << s.error().message;
  EXPECT_GE(link_.counters().reconnects, 1u);
}

TEST(ZlacRegisters, StatusBlockDecodesFaultsEncodersAndSignedSpeeds) {
  z::Status s;
  s.fault = {z::kFaultHall, 0};
  s.encoder_counts = {-70000, 123456};
  s.speed_0p1rpm = {-1234, 567};
  const auto regs = z::encode_status(s);
  z::Status d;
  ASSERT_TRUE(z::decode_status(regs, d));
  EXPECT_EQ(d, s);
  EXPECT_FALSE(z::decode_status(std::span(regs).first(7), d));
  EXPECT_EQ(z::to_motor_faults(z::kFaultHall), kMotorFaultEncoder);
  EXPECT_EQ(z::to_motor_faults(z::kFaultUnderVoltage | z::kFaultMotorOverTemperature),
            kMotorFaultUnderVoltage | kMotorFaultOverTemperature);
  EXPECT_EQ(z::rpm_register(-40000), 0x8000);
  EXPECT_EQ(z::ramp_time_ms(0.0), z::kMaxRampMs);
}

}  // namespace
}  // namespace ge::hal::linux_hal
