# Kernel tier (label "kernel"): the Linux drivers against a real kernel. scripts/kernel-vm
# boots Debian's kernel in qemu (TCG) from an initramfs with vcan, vivid, uinput, joydev and
# gpio-mockup (built out of tree by scripts/gpio-mockup-module) loaded and runs
# ge_kernel_tests in it: the SocketCAN and ODrive tests over a real vcan0, controller state
# (error-passive, bus-off) from slcan on a pty, the V4L2 tests
# against vivid (with and without the MJPEG decoder), the joystick driver against a uinput
# gamepad through joydev, HC-SR04 timing through libgpiod on gpio-mockup (tests/linux/*). The binary is linked -static because the initramfs holds no
# libraries. It skips (77) only where qemu-system-x86_64 or a kernel image is missing.
#
# Only in native, unsanitized Debug builds: a sanitizer runtime does not link -static, and a
# cross build's binary would need another qemu system.
set(ge_kernel_default OFF)
if(CMAKE_BUILD_TYPE STREQUAL "Debug" AND NOT CMAKE_CROSSCOMPILING
   AND NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize" AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set(ge_kernel_default ON)
endif()
option(GE_KERNEL_TESTS "Build and run the kernel tier (qemu VM)" ${ge_kernel_default})
if(NOT GE_KERNEL_TESTS)
  return()
endif()

set(GE_LINUX_TESTS_DIR ${CMAKE_SOURCE_DIR}/tests/linux)
add_executable(ge_kernel_tests
  ${GE_LINUX_TESTS_DIR}/socketcan_bus_test.cpp
  ${GE_LINUX_TESTS_DIR}/odrive_motor_controller_test.cpp
  ${GE_LINUX_TESTS_DIR}/v4l2_camera_test.cpp
  ${GE_LINUX_TESTS_DIR}/linux_joystick_uinput_test.cpp
  ${GE_LINUX_TESTS_DIR}/socketcan_slcan_test.cpp
)
target_include_directories(ge_kernel_tests PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(ge_kernel_tests PRIVATE ge_hal_linux ge_hal_mock gmock gtest_main ge_warnings)
# V4l2Camera with the MJPEG decoder against vivid: the decoder's source is compiled in here
# because ge_hal_jpeg links the shared libjpeg and this binary is -static (libjpeg.a).
find_library(GE_JPEG_STATIC_LIBRARY NAMES libjpeg.a)
if(TARGET ge_hal_jpeg AND GE_JPEG_STATIC_LIBRARY)
  target_sources(ge_kernel_tests PRIVATE ${CMAKE_SOURCE_DIR}/hal/linux/libjpeg_mjpeg_decoder.cpp
                                         ${GE_LINUX_TESTS_DIR}/v4l2_mjpeg_vivid_test.cpp)
  target_include_directories(ge_kernel_tests SYSTEM PRIVATE ${GE_JPEG_INCLUDE_DIR})
  target_link_libraries(ge_kernel_tests PRIVATE ${GE_JPEG_STATIC_LIBRARY})
endif()
# HC-SR04 through libgpiod on gpio-mockup (scripts/gpio-mockup-module builds it, the VM loads
# it): gpiod_line.cpp compiled in, against libgpiod.a, for the same reason.
find_library(GE_GPIOD_STATIC_LIBRARY NAMES libgpiod.a)
if(TARGET ge_hal_gpiod AND GE_GPIOD_STATIC_LIBRARY)
  target_sources(ge_kernel_tests PRIVATE ${CMAKE_SOURCE_DIR}/hal/linux/gpiod_line.cpp
                                         ${GE_LINUX_TESTS_DIR}/hcsr04_gpio_mockup_test.cpp)
  target_include_directories(ge_kernel_tests SYSTEM PRIVATE ${GE_GPIOD_INCLUDE_DIR})
  target_link_libraries(ge_kernel_tests PRIVATE ${GE_GPIOD_STATIC_LIBRARY})
endif()
# GE_TESTS_OWN_DEVICES: here the vcan0 and vivid tests own their device (tests/linux/device_tests.hpp).
target_compile_definitions(ge_kernel_tests PRIVATE GE_TESTS_UNDER_QEMU_USER=0 GE_TESTS_OWN_DEVICES=1)
target_link_options(ge_kernel_tests PRIVATE -static)

# The VM (qemu TCG, one vCPU) takes about 40 s on an idle machine; with the rest of the
# dev tier beside it on two loaded cores it can take several times that (kernel-vm's default
# bound is 240 s). Both bounds are far above it, the VM's (540 s) below the test's (600 s),
# so a slow run still prints its console and verdict instead of being killed by ctest.
add_test(NAME Kernel.DriversInAVm
         COMMAND ${CMAKE_SOURCE_DIR}/scripts/kernel-vm --work ${CMAKE_CURRENT_BINARY_DIR}/vm
                 --timeout 540 $<TARGET_FILE:ge_kernel_tests>)
set_tests_properties(Kernel.DriversInAVm PROPERTIES LABELS "kernel" TIMEOUT 600
                     SKIP_RETURN_CODE 77)
