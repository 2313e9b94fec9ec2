#pragma once
// GpiodLine: hal::GpioLine on libgpiod 1.6 (Debian 12). An output (HC-SR04 trigger) or an
// input requested for both-edge events, stamped by the kernel (CLOCK_MONOTONIC on kernels
// since 5.7, the same clock as the rest of the stack). <gpiod.h> stays in the .cpp.

#include <string>

#include "hal/gpio_line.hpp"

namespace ge::hal::linux_hal {

class GpiodLine final : public GpioLine {
 public:
  enum class Mode : bool { kOutput, kBothEdges };

  // chip: "gpiochip0" or a path; offset: the line on that chip. Start-up path.
  // Errors: kDisconnected (no such chip or line), kIo (busy: another consumer holds it).
  [[nodiscard]] static core::Result<GpiodLine> open(const std::string& chip, unsigned offset,
                                                    Mode mode, const char* consumer = "groundeye");
  GpiodLine(GpiodLine&& o) noexcept;
  GpiodLine& operator=(GpiodLine&& o) noexcept;
  GpiodLine(const GpiodLine&) = delete;
  GpiodLine& operator=(const GpiodLine&) = delete;
  ~GpiodLine() override;

  [[nodiscard]] core::Status set_value(bool high) noexcept override;
  [[nodiscard]] core::Result<bool> get_value() noexcept override;
  [[nodiscard]] core::Result<EdgeEvent> read_edge(core::Nanos timeout_ns) noexcept override;

 private:
  GpiodLine(void* chip, void* line, Mode mode) noexcept : chip_(chip), line_(line), mode_(mode) {}
  void* chip_ = nullptr;  // gpiod_chip*
  void* line_ = nullptr;  // gpiod_line*
  Mode mode_ = Mode::kOutput;
};

}  // namespace ge::hal::linux_hal
