# Linux drivers against real peers (hal label): SocketCAN over a socketpair, the ODrive
# driver against the simulated ODrive, termios and the WitMotion IMU over a pty, ZLAC8015D
# against a real libmodbus RTU server, HC-SR04 timing, V4L2 against vivid (skips without).
# Tests needing a real device (vcan0, vivid, a gpio chip) skip here and run in the kernel
# tier's VM (tests/kernel/).
add_executable(ge_linux_tests
  socketcan_bus_test.cpp
  odrive_can_protocol_test.cpp
  odrive_motor_controller_test.cpp
  witmotion_parser_test.cpp
  termios_serial_port_test.cpp
  hcsr04_test.cpp
  v4l2_camera_test.cpp
  linux_joystick_test.cpp
)
target_include_directories(ge_linux_tests PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(ge_linux_tests PRIVATE ge_hal_linux ge_hal_mock ge_alloc_guard gmock gtest_main
                                             ge_warnings util)
# Under qemu-user (cross builds) some socket control messages are not translated.
target_compile_definitions(ge_linux_tests
                           PRIVATE GE_TESTS_UNDER_QEMU_USER=$<BOOL:${CMAKE_CROSSCOMPILING}>)
gtest_discover_tests(ge_linux_tests PROPERTIES LABELS "hal" DISCOVERY_MODE PRE_TEST
                     DISCOVERY_TIMEOUT 60)

# Fuzz targets for the decoders of external bytes (tests/fuzz/linux_*.cpp, label "fuzz").
# Each is a libFuzzer target; here it links a small driver that replays fixed-seed random
# inputs, so GCC builds run it as a test. They are registered from this folder so that
# tests/fuzz/CMakeLists.txt stays with the protocol's fuzz targets.
set(GE_LINUX_FUZZ_DIR ${CMAKE_SOURCE_DIR}/tests/fuzz)
function(ge_linux_fuzz name)
  add_executable(${name} ${GE_LINUX_FUZZ_DIR}/linux_fuzz_driver.cpp ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ge_warnings)
  add_test(NAME Fuzz.${name} COMMAND ${name} --random 200000)
  set_tests_properties(Fuzz.${name} PROPERTIES LABELS "fuzz" TIMEOUT 300)
endfunction()

ge_linux_fuzz(ge_fuzz_linux_can_payload ${GE_LINUX_FUZZ_DIR}/linux_can_payload_fuzz.cpp)
target_link_libraries(ge_fuzz_linux_can_payload PRIVATE ge_hal_linux ge_hal_mock)

if(TARGET ge_hal_modbus)
  add_executable(ge_linux_modbus_tests zlac_motor_controller_test.cpp fake_zlac_server.cpp)
  target_link_libraries(ge_linux_modbus_tests PRIVATE ge_hal_modbus gtest_main ge_warnings util)
  gtest_discover_tests(ge_linux_modbus_tests PROPERTIES LABELS "hal" DISCOVERY_MODE PRE_TEST
                       DISCOVERY_TIMEOUT 60)
endif()
ge_linux_fuzz(ge_fuzz_linux_witmotion ${GE_LINUX_FUZZ_DIR}/linux_witmotion_fuzz.cpp)
target_link_libraries(ge_fuzz_linux_witmotion PRIVATE ge_hal_linux ge_hal_mock)
ge_linux_fuzz(ge_fuzz_linux_zlac_status ${GE_LINUX_FUZZ_DIR}/linux_zlac_status_fuzz.cpp)
target_link_libraries(ge_fuzz_linux_zlac_status PRIVATE ge_hal_linux)

if(TARGET ge_hal_gpiod)
  add_executable(ge_linux_gpiod_tests gpiod_line_test.cpp)
  target_link_libraries(ge_linux_gpiod_tests PRIVATE ge_hal_gpiod gtest_main ge_warnings)
  gtest_discover_tests(ge_linux_gpiod_tests PROPERTIES LABELS "hal" DISCOVERY_MODE PRE_TEST)
endif()

# MJPEG decoding (libjpeg-turbo with an arena memory manager): needs ge_hal_jpeg.
if(TARGET ge_hal_jpeg)
  add_executable(ge_linux_jpeg_tests mjpeg_decoder_test.cpp)
  target_include_directories(ge_linux_jpeg_tests PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(ge_linux_jpeg_tests PRIVATE ge_hal_jpeg ge_alloc_guard gmock gtest_main
                                                    ge_warnings)
  gtest_discover_tests(ge_linux_jpeg_tests PROPERTIES LABELS "hal" DISCOVERY_MODE PRE_TEST)
  # A decode costs far more than the other decoders' inputs: fewer random inputs.
  add_executable(ge_fuzz_linux_mjpeg ${GE_LINUX_FUZZ_DIR}/linux_fuzz_driver.cpp
                                     ${GE_LINUX_FUZZ_DIR}/linux_mjpeg_fuzz.cpp)
  target_include_directories(ge_fuzz_linux_mjpeg PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(ge_fuzz_linux_mjpeg PRIVATE ge_hal_jpeg ge_warnings)
  add_test(NAME Fuzz.ge_fuzz_linux_mjpeg COMMAND ge_fuzz_linux_mjpeg --random 100000)
  set_tests_properties(Fuzz.ge_fuzz_linux_mjpeg PROPERTIES LABELS "fuzz" TIMEOUT 300)
endif()
