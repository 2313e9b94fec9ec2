#pragma once
// Tests against a real kernel device with a fixed name (vcan0, the vivid capture node) run
// only in the kernel tier's VM, where ge_kernel_tests runs them one after another and owns
// the device. On a host that happens to have one, ctest runs ge_linux_tests' tests as
// parallel processes (and other tiers or programs may use the device too): they would see
// each other's CAN frames, or find the vivid node busy or "disconnected" by another test.
// tests/kernel/CMakeLists.txt defines GE_TESTS_OWN_DEVICES=1 for ge_kernel_tests.

#ifndef GE_TESTS_OWN_DEVICES
#define GE_TESTS_OWN_DEVICES 0
#endif

namespace ge::test {

inline constexpr bool kOwnDevices = GE_TESTS_OWN_DEVICES != 0;
inline constexpr const char* kSharedDeviceSkip =
    "a shared device: this test runs in the kernel tier's VM (tests/linux/device_tests.hpp)";

}  // namespace ge::test
