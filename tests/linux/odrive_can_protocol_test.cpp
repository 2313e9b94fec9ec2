// The CAN Simple codec against the firmware 0.6 byte layout.

#include "hal/linux/odrive_can_protocol.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hal/motor_controller.hpp"

namespace ge::hal::odrive {
namespace {

TEST(OdriveCanProtocol, IdIsNodeShiftedByFiveOrCommand) {
  EXPECT_EQ(make_id(3, Cmd::kSetInputVel), 0x06Du);
  EXPECT_EQ(make_id(0x3F, Cmd::kClearErrors), 0x7F8u);
  EXPECT_EQ(node_of(0x06D), 3u);
  EXPECT_EQ(cmd_of(0x06D), 0x0D);
}

TEST(OdriveCanProtocol, SetInputVelIsTwoLittleEndianFloats) {
  const CanFrame f = encode_set_input_vel(1, {1.0F, -2.0F});
  EXPECT_EQ(f.id, 0x02Du);
  EXPECT_EQ(f.dlc, 8);
  const std::array<std::uint8_t, 8> expected{0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0xC0};
  EXPECT_EQ(f.data, expected);
  EXPECT_EQ(decode_set_input_vel(f), (InputVel{1.0F, -2.0F}));
}

TEST(OdriveCanProtocol, HeartbeatLayoutIsErrorStateResultTrajectory) {
  CanFrame f;
  f.id = make_id(2, Cmd::kHeartbeat);
  f.dlc = 8;
  f.data = {0x00, 0x00, 0x00, 0x01, 8, 0, 1, 0};  // WATCHDOG_TIMER_EXPIRED, closed loop
  const auto hb = decode_heartbeat(f);
  ASSERT_TRUE(hb.has_value());
  EXPECT_EQ(hb->axis_error, static_cast<std::uint32_t>(kErrWatchdogTimerExpired));
  EXPECT_EQ(hb->axis_state, AxisState::kClosedLoopControl);
  EXPECT_TRUE(hb->trajectory_done);
  EXPECT_EQ(encode_heartbeat(2, *hb).data, f.data);
}

TEST(OdriveCanProtocol, EveryMessageRoundTrips) {
  EXPECT_EQ(decode_encoder_estimates(encode_encoder_estimates(4, {12.5F, -3.25F})),
            (EncoderEstimates{12.5F, -3.25F}));
  EXPECT_EQ(decode_error_status(encode_error_status(4, {0x20, 0x1000})),
            (ErrorStatus{0x20, 0x1000}));
  EXPECT_EQ(decode_set_axis_state(encode_set_axis_state(4, AxisState::kIdle)), AxisState::kIdle);
  const ControllerMode m{ControlMode::kVelocity, InputMode::kVelRamp};
  EXPECT_EQ(decode_set_controller_mode(encode_set_controller_mode(4, m)), m);
  EXPECT_EQ(decode_set_limits(encode_set_limits(4, {20.0F, 10.0F})), (Limits{20.0F, 10.0F}));
  EXPECT_EQ(encode_estop(4).dlc, 0);
  EXPECT_EQ(encode_clear_errors(4).dlc, 1);
  EXPECT_TRUE(encode_request(4, Cmd::kGetEncoderEstimates).remote);
}

TEST(OdriveCanProtocol, DecodersRejectTheWrongCommandLengthFormatOrValue) {
  CanFrame vel = encode_set_input_vel(1, {1.0F, 0.0F});
  EXPECT_FALSE(decode_heartbeat(vel).has_value());  // other command
  CanFrame short_vel = vel;
  short_vel.dlc = 7;
  EXPECT_FALSE(decode_set_input_vel(short_vel).has_value());
  CanFrame ext = vel;
  ext.extended = true;
  EXPECT_FALSE(decode_set_input_vel(ext).has_value());
  CanFrame rtr = vel;
  rtr.remote = true;
  EXPECT_FALSE(decode_set_input_vel(rtr).has_value());
  const CanFrame nan = encode_set_input_vel(1, {std::numeric_limits<float>::quiet_NaN(), 0.0F});
  EXPECT_FALSE(decode_set_input_vel(nan).has_value());
  CanFrame bad_state = encode_heartbeat(1, {});
  bad_state.data[4] = 200;
  EXPECT_FALSE(decode_heartbeat(bad_state).has_value());
  CanFrame bad_mode = encode_set_controller_mode(1, {});
  bad_mode.data[0] = 9;
  EXPECT_FALSE(decode_set_controller_mode(bad_mode).has_value());
}

TEST(OdriveCanProtocol, OdriveErrorsMapOntoMotorFaults) {
  EXPECT_EQ(to_motor_faults(0), kMotorFaultNone);
  EXPECT_EQ(to_motor_faults(kErrDcBusUnderVoltage), kMotorFaultUnderVoltage);
  EXPECT_EQ(to_motor_faults(kErrWatchdogTimerExpired), kMotorFaultCommLost);
  EXPECT_EQ(to_motor_faults(kErrEstopRequested | kErrMotorOverTemp),
            kMotorFaultEstop | kMotorFaultOverTemperature);
  EXPECT_EQ(to_motor_faults(0x80000000u), kMotorFaultOther);
}

}  // namespace
}  // namespace ge::hal::odrive
