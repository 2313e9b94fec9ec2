// The groundeye MCU node on an STM32F405: clocks, peripherals, watchdog, then the portable
// node logic (firmware/core/node.hpp) in a loop. Everything board-specific stays here and
// in drivers.cpp; the node sees only the interfaces.
#include "firmware/board/stm32f405/board_config.hpp"
#include "firmware/board/stm32f405/drivers.hpp"
#include "firmware/core/node.hpp"

namespace {

ge::board::Tim2MicrosAndCapture g_tim2;
ge::board::UartLink g_uart;

}  // namespace

extern "C" void tim2_irq_handler() {
  g_tim2.on_irq();
}
extern "C" void usart1_irq_handler() {
  g_uart.on_irq();
}

extern "C" int ge_main() {
  using namespace ge;
  const proto::ResetCause reset_cause = board::read_and_clear_reset_cause();
  const board::Clocks clocks = board::init_clock_tree();
  g_tim2.init(clocks);
  g_uart.init(clocks, board::kHostBaud);

  static board::RangerTriggers triggers(g_tim2);
  static board::I2c1 i2c(g_tim2);
  static board::Drive drive;
  static board::EstopInput estop;
  static board::BxCan can;
  static board::Watchdog watchdog;
  triggers.init();
  i2c.init(clocks);
  drive.init(clocks);
  estop.init();
  can.init(clocks);
  static board::UartCanLink link(g_uart, can);

  firmware::BoardInfo info;
  info.build_id = GE_FIRMWARE_BUILD_ID;
  info.reset_cause = reset_cause;
  info.ranger_count = board::kRangerCount;
  info.geometry.mm_per_count_q16 = board::kMmPerCountQ16;
  static firmware::Node node(
      firmware::NodePeripherals{g_tim2, link, triggers, g_tim2, i2c, drive, drive, estop}, info);

  watchdog.start_250ms();
  node.start();
  for (;;) {
    node.poll();
    watchdog.kick();
  }
}
