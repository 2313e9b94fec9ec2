# Kernel tier (label "kernel"): the Linux drivers against a real kernel. scripts/kernel-vm
# boots Debian's kernel in qemu (TCG) from an initramfs with vcan and vivid loaded and runs
# ge_kernel_tests in it: the SocketCAN and ODrive tests over a real vcan0, the V4L2 tests
# against vivid (tests/linux/*). The binary is linked -static because the initramfs holds no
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
)
target_include_directories(ge_kernel_tests PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(ge_kernel_tests PRIVATE ge_hal_linux ge_hal_mock gmock gtest_main ge_warnings)
target_compile_definitions(ge_kernel_tests PRIVATE GE_TESTS_UNDER_QEMU_USER=0)
target_link_options(ge_kernel_tests PRIVATE -static)

add_test(NAME Kernel.DriversInAVm
         COMMAND ${CMAKE_SOURCE_DIR}/scripts/kernel-vm --work ${CMAKE_CURRENT_BINARY_DIR}/vm
                 $<TARGET_FILE:ge_kernel_tests>)
set_tests_properties(Kernel.DriversInAVm PROPERTIES LABELS "kernel" TIMEOUT 300
                     SKIP_RETURN_CODE 77)
