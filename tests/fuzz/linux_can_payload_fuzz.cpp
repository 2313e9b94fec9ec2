// Fuzz target: CAN frames off the bus into the ODrive CAN Simple decoders and into the
// ODrive driver and simulated ODrive that consume them. Input layout: 2 bytes id (11 bits
// used, top bit of byte 1 selects extended, next one remote), 1 byte dlc (any value: the
// decoders must reject dlc > 8), then up to 8 data bytes; repeated while bytes last.

#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "hal/linux/odrive_can_protocol.hpp"
#include "hal/linux/odrive_motor_controller.hpp"
#include "hal/linux/odrive_sim.hpp"
#include "hal/mock/mock_can_bus.hpp"

namespace od = ge::hal::odrive;

namespace {

void check_round_trip(const ge::hal::CanFrame& f) {
  // Whatever decodes must encode back to the same payload bytes that carry meaning.
  if (const auto v = od::decode_set_input_vel(f)) {
    const ge::hal::CanFrame e = od::encode_set_input_vel(od::node_of(f.id), *v);
    for (std::size_t i = 0; i < 8; ++i) {
      if (e.data[i] != f.data[i]) std::abort();
    }
  }
  if (const auto hb = od::decode_heartbeat(f)) {
    if (od::encode_heartbeat(od::node_of(f.id), *hb).data[4] != f.data[4]) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ge::core::ManualClock clock;
  auto pair = ge::hal::mock::MockCanBus::make_pair(clock);
  ge::hal::linux_hal::OdriveMotorController ctl(pair.a, clock, {});
  ge::hal::linux_hal::SimOdrive sim(pair.b, clock, {});
  std::size_t at = 0;
  while (at + 3 <= size) {
    ge::hal::CanFrame f;
    f.id = (static_cast<std::uint32_t>(data[at] | (data[at + 1] << 8))) & 0x7FF;
    f.extended = (data[at + 1] & 0x80) != 0;
    f.remote = (data[at + 1] & 0x40) != 0;
    f.dlc = data[at + 2];
    at += 3;
    for (std::size_t i = 0; i < 8 && at < size; ++i) f.data[i] = data[at++];
    (void)od::decode_heartbeat(f);
    (void)od::decode_encoder_estimates(f);
    (void)od::decode_error_status(f);
    (void)od::decode_set_axis_state(f);
    (void)od::decode_set_controller_mode(f);
    (void)od::decode_set_input_vel(f);
    (void)od::decode_set_limits(f);
    check_round_trip(f);
    if (f.dlc <= 8) {
      (void)pair.a.inject(f);  // to the driver
      (void)pair.b.inject(f);  // to the simulated ODrive
    }
    clock.advance(ge::core::kNanosPerMilli);
    ge::core::Result<ge::hal::MotorState> st = ctl.state();
    if (!st.ok()) std::abort();  // state() never fails on this driver
    (void)ctl.set_velocity({100, -100});
    sim.step(0);
  }
  return 0;
}
