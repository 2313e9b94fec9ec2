// HC-SR04 timing through libgpiod on a real GPIO chip: the kernel's gpio-mockup driver,
// built out of tree by scripts/gpio-mockup-module and loaded in the kernel tier's VM
// (gpio_mockup_ranges=-1,4: one chip, 4 lines). The test plays the sensor: after the
// driver's trigger pulse it drives the echo line high and low through gpio-mockup's debugfs
// files (/sys/kernel/debug/gpio-mockup/gpiochipN/<offset>), which raise real edge
// interrupts (irq_sim) stamped by the kernel. The pulse width is known only within the
// time the two writes took, so the measured distance must fall in the range those bounds
// give. Skips where no gpio-mockup chip exists (only the VM has one).

#include <fcntl.h>
#include <gtest/gtest.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>

#include "hal/linux/gpiod_line.hpp"
#include "hal/linux/hcsr04_array.hpp"
#include "hal/linux/hcsr04_echo_timer.hpp"
#include "host/core/clock.hpp"

namespace ge::hal::linux_hal {
namespace {

constexpr const char* kMockupDebugfs = "/sys/kernel/debug/gpio-mockup";
constexpr unsigned kTrigger = 0;
constexpr unsigned kEcho = 1;

std::optional<std::string> mockup_chip() {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(kMockupDebugfs, ec)) {
    return e.path().filename().string();  // "gpiochipN"
  }
  return std::nullopt;
}

core::Nanos mono_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<core::Nanos>(ts.tv_sec) * core::kNanosPerSecond + ts.tv_nsec;
}

// Drives one line through gpio-mockup's debugfs pull file.
class MockupPull {
 public:
  MockupPull(const std::string& chip, unsigned offset)
      : fd_(::open(
            (std::string(kMockupDebugfs) + "/" + chip + "/" + std::to_string(offset)).c_str(),
            O_WRONLY | O_CLOEXEC)) {}
  ~MockupPull() {
    if (fd_ >= 0) ::close(fd_);
  }
  [[nodiscard]] bool ok() const { return fd_ >= 0; }
  // The file is not seekable (no pwrite); each write() is parsed on its own.
  bool set(bool high) const { return ::write(fd_, high ? "1" : "0", 1) == 1; }

 private:
  int fd_;
};

struct Pulse {
  core::Nanos min_width_ns = 0;  // between the end of the rising write and the start of the falling
  core::Nanos max_width_ns = 0;  // between the start of the rising write and the end of the falling
};

TEST(Hcsr04OnGpioMockup, AnEchoPulseOnARealChipIsTimedFromKernelEdgeStamps) {
  const std::optional<std::string> chip = mockup_chip();
  if (!chip) GTEST_SKIP() << "no gpio-mockup chip (the kernel tier loads one)";
  const std::string dev = "/dev/" + *chip;
  core::Result<GpiodLine> trigger = GpiodLine::open(dev, kTrigger, GpiodLine::Mode::kOutput);
  ASSERT_TRUE(trigger.ok()) << trigger.error().message;
  core::Result<GpiodLine> echo = GpiodLine::open(dev, kEcho, GpiodLine::Mode::kBothEdges);
  ASSERT_TRUE(echo.ok()) << echo.error().message;
  MockupPull pull(*chip, kEcho);
  ASSERT_TRUE(pull.ok()) << "cannot open gpio-mockup's debugfs file for line " << kEcho;
  ASSERT_TRUE(pull.set(false));

  const core::MonotonicClock clock;
  hcsr04::EchoLimits limits;
  // Under qemu TCG on a loaded two-core machine a thread's wake-up can take far more than
  // the milliseconds it takes on an idle one (0.5 s was within reach): windows of seconds,
  // which only a broken edge path waits out, and a max_mm above any width they allow, so a
  // stretched pulse is still a reading (checked against the measured width below).
  limits.rise_timeout_ns = 5 * core::kNanosPerSecond;
  limits.fall_timeout_ns = 10 * core::kNanosPerSecond;
  limits.no_echo_width_ns = 9 * core::kNanosPerSecond;
  limits.max_mm = 2'000'000;  // 9 s of echo is 1.55 km at 20 C
  const std::array<Hcsr04Sensor, 1> sensors{Hcsr04Sensor{&*trigger, &*echo, limits}};
  Hcsr04Array array(sensors, clock, 0);

  for (const core::Nanos width_ns : {3 * core::kNanosPerMilli, 12 * core::kNanosPerMilli}) {
    std::atomic<bool> go{false};
    Pulse pulse;
    std::thread sensor([&] {
      while (!go.load(std::memory_order_acquire)) std::this_thread::yield();
      // The driver's 10 us trigger pulse comes right after `go`; echo follows it.
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      const core::Nanos r0 = mono_ns();
      (void)pull.set(true);
      const core::Nanos r1 = mono_ns();
      const core::Nanos until = r0 + width_ns;
      while (mono_ns() < until) std::this_thread::sleep_for(std::chrono::microseconds(200));
      const core::Nanos f0 = mono_ns();
      (void)pull.set(false);
      const core::Nanos f1 = mono_ns();
      pulse = {f0 - r1, f1 - r0};
    });
    go.store(true, std::memory_order_release);
    const core::Status s = array.measure_next();
    sensor.join();
    ASSERT_TRUE(s.ok()) << s.error().message;
    std::array<RangeReading, 1> out{};
    ASSERT_TRUE(array.read(out).ok());
    ASSERT_EQ(out[0].status, RangeStatus::kValid) << "width " << width_ns;
    const std::uint32_t lo = hcsr04::echo_width_to_mm(pulse.min_width_ns, limits.temperature_c);
    const std::uint32_t hi = hcsr04::echo_width_to_mm(pulse.max_width_ns, limits.temperature_c);
    EXPECT_GE(out[0].range_mm + 1, lo)
        << "pulse between " << pulse.min_width_ns << " and " << pulse.max_width_ns << " ns";
    EXPECT_LE(out[0].range_mm, hi + 1)
        << "pulse between " << pulse.min_width_ns << " and " << pulse.max_width_ns << " ns";
    RecordProperty("range_mm_" + std::to_string(width_ns / core::kNanosPerMilli) + "ms",
                   std::to_string(out[0].range_mm));
    std::printf("HC-SR04 on gpio-mockup: %lld ms pulse (%lld..%lld ns) -> %u mm (bounds %u..%u)\n",
                static_cast<long long>(width_ns / core::kNanosPerMilli),
                static_cast<long long>(pulse.min_width_ns),
                static_cast<long long>(pulse.max_width_ns), out[0].range_mm, lo, hi);
  }
  EXPECT_EQ(array.fault_count(0), 0u);
}

TEST(Hcsr04OnGpioMockup, NoEchoAtAllIsAFaultAfterTheRiseTimeOut) {
  const std::optional<std::string> chip = mockup_chip();
  if (!chip) GTEST_SKIP() << "no gpio-mockup chip (the kernel tier loads one)";
  const std::string dev = "/dev/" + *chip;
  core::Result<GpiodLine> trigger = GpiodLine::open(dev, kTrigger, GpiodLine::Mode::kOutput);
  ASSERT_TRUE(trigger.ok()) << trigger.error().message;
  core::Result<GpiodLine> echo = GpiodLine::open(dev, kEcho, GpiodLine::Mode::kBothEdges);
  ASSERT_TRUE(echo.ok()) << echo.error().message;
  ASSERT_TRUE(trigger->get_value().ok());
  const core::MonotonicClock clock;
  hcsr04::EchoLimits limits;  // default 10 ms rise time-out
  const std::array<Hcsr04Sensor, 1> sensors{Hcsr04Sensor{&*trigger, &*echo, limits}};
  Hcsr04Array array(sensors, clock, 0);
  ASSERT_TRUE(array.measure_next().ok());
  std::array<RangeReading, 1> out{};
  ASSERT_TRUE(array.read(out).ok());
  EXPECT_EQ(out[0].status, RangeStatus::kFault);
  EXPECT_EQ(array.fault_count(0), 1u);
}

}  // namespace
}  // namespace ge::hal::linux_hal
