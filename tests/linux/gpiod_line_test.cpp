// GpiodLine on a real GPIO chip. A build machine has none; the kernel's gpio-sim module
// makes one (configfs, root). Set GE_GPIO_TEST_CHIP to such a chip (offset 0 is requested
// as an output, offset 1 for edge events) to run the second test; without it, it skips.
// The kernel tier's VM has a gpio-mockup chip: hcsr04_gpio_mockup_test.cpp runs there.

#include "hal/linux/gpiod_line.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

namespace ge::hal::linux_hal {
namespace {

TEST(GpiodLine, AMissingChipIsDisconnected) {
  core::Result<GpiodLine> l = GpiodLine::open("gpiochip-nope", 0, GpiodLine::Mode::kOutput);
  ASSERT_FALSE(l.ok());
  EXPECT_EQ(l.error().code, core::ErrorCode::kDisconnected);
}

TEST(GpiodLine, OutputReadsBackAndEdgeLineTimesOut) {
  const char* chip = std::getenv("GE_GPIO_TEST_CHIP");
  if (chip == nullptr) GTEST_SKIP() << "set GE_GPIO_TEST_CHIP to a gpio-sim chip to run";
  core::Result<GpiodLine> out = GpiodLine::open(chip, 0, GpiodLine::Mode::kOutput);
  ASSERT_TRUE(out.ok()) << out.error().message;
  ASSERT_TRUE(out->set_value(true).ok());
  EXPECT_TRUE(out->get_value().value_or(false));
  EXPECT_EQ(out->read_edge(0).error().code, core::ErrorCode::kNotSupported);
  core::Result<GpiodLine> in = GpiodLine::open(chip, 1, GpiodLine::Mode::kBothEdges);
  ASSERT_TRUE(in.ok()) << in.error().message;
  EXPECT_EQ(in->read_edge(core::kNanosPerMilli).error().code, core::ErrorCode::kWouldBlock);
  EXPECT_EQ(in->set_value(true).error().code, core::ErrorCode::kNotSupported);
}

}  // namespace
}  // namespace ge::hal::linux_hal
