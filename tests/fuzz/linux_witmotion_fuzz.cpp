// Fuzz target: arbitrary bytes into the WitMotion parser and the IMU driver built on it
// (through a mock serial port delivering odd-sized chunks). Every packet the parser accepts
// must re-encode to the same 11 bytes.

#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "hal/linux/witmotion_imu.hpp"
#include "hal/linux/witmotion_parser.hpp"
#include "hal/mock/mock_serial_port.hpp"

namespace w = ge::hal::witmotion;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  w::Parser parser;
  for (std::size_t i = 0; i < size; ++i) {
    if (const auto p = parser.push(data[i])) {
      const auto bytes = w::encode(*p);
      if (i + 1 < w::kPacketBytes) std::abort();  // a packet needs 11 bytes
      for (std::size_t k = 0; k < w::kPacketBytes; ++k) {
        if (bytes[k] != data[i + 1 - w::kPacketBytes + k]) std::abort();
      }
    }
  }
  ge::hal::mock::MockSerialPortPair pair(4096);
  pair.a.set_max_read_chunk(size % 13 + 1);
  const ge::core::ManualClock clock;
  ge::hal::linux_hal::WitmotionImu imu(pair.a, clock);
  (void)pair.b.write({data, size});
  for (int n = 0; n < 8; ++n) {
    ge::core::Result<ge::hal::ImuSample> s = imu.read();
    if (s.ok() && (s->roll_mrad < -3142 || s->roll_mrad > 3142)) std::abort();
  }
  return 0;
}
