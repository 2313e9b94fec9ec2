# Firmware tier: proto/ and firmware/core on the host, against models of the peripherals
# (firmware/virtual/sim_peripherals.hpp). The same sources build for the MCU image.
add_executable(ge_firmware_tests
  dbc_test.cpp
  encoder_fault_test.cpp
  imu_test.cpp
  node_test.cpp
  proto_codec_test.cpp
  ranger_scheduler_test.cpp
  speed_loop_test.cpp
)
target_link_libraries(ge_firmware_tests PRIVATE ge_firmware_sim ge_proto ge_alloc_guard gtest_main
                      ge_warnings)
target_compile_definitions(ge_firmware_tests PRIVATE
                           GE_PROTO_DBC_PATH="${CMAKE_SOURCE_DIR}/proto/groundeye.dbc")
gtest_discover_tests(ge_firmware_tests PROPERTIES LABELS "firmware" DISCOVERY_MODE PRE_TEST)

# The checked-in generated files must match the schema.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_test(NAME proto_generated_current
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/proto/tools/generate.py --check)
  set_tests_properties(proto_generated_current PROPERTIES LABELS "firmware")
endif()

# The host's MCU link driver against the node: lockstep, and the virtual MCU over a pty.
add_executable(ge_mcu_link_tests mcu_link_test.cpp)
target_link_libraries(ge_mcu_link_tests PRIVATE ge_hal_mcu ge_hal_mock ge_firmware_sim gtest_main
                      ge_warnings util)
# Cross builds run the tests under qemu-user, which does not follow exec() into a second
# foreign binary: there the pty bench skips (the lockstep tests still run).
if(CMAKE_CROSSCOMPILING)
  target_compile_definitions(ge_mcu_link_tests PRIVATE GE_VIRTUAL_MCU_PATH="")
else()
  target_compile_definitions(ge_mcu_link_tests PRIVATE
                             GE_VIRTUAL_MCU_PATH="$<TARGET_FILE:ge_virtual_mcu>")
endif()
add_dependencies(ge_mcu_link_tests ge_virtual_mcu)
# RUN_SERIAL: the virtual-MCU bench runs in real time (a 100 ms heartbeat time-out); it
# must not share the two cores with the rest of the suite.
gtest_discover_tests(ge_mcu_link_tests PROPERTIES LABELS "firmware" RUN_SERIAL TRUE DISCOVERY_MODE PRE_TEST)

# The virtual MCU driven by the simulated world, in lockstep (firmware/virtual/world_mcu.hpp).
add_executable(ge_world_mcu_tests world_mcu_test.cpp)
target_link_libraries(ge_world_mcu_tests PRIVATE ge_virtual_mcu_world ge_alloc_guard gtest_main
                      ge_warnings)
gtest_discover_tests(ge_world_mcu_tests PROPERTIES LABELS "firmware" DISCOVERY_MODE PRE_TEST)

# The composition root's MCU drivers (host/app/drivers.cpp) with a simulated world, on the
# shipped robot file host/app/robots/mcu-sim.yaml. Only where the program builds.
if(TARGET ge_app)
  set(GE_MCU_SIM_ROBOT_FILE ${CMAKE_SOURCE_DIR}/host/app/robots/mcu-sim.yaml)
  add_executable(ge_mcu_drivers_tests mcu_drivers_test.cpp)
  target_link_libraries(ge_mcu_drivers_tests PRIVATE ge_app gtest_main ge_warnings)
  target_compile_definitions(ge_mcu_drivers_tests PRIVATE
                             GE_MCU_SIM_ROBOT="${GE_MCU_SIM_ROBOT_FILE}")
  gtest_discover_tests(ge_mcu_drivers_tests PROPERTIES LABELS "firmware" DISCOVERY_MODE PRE_TEST)
endif()

# McuLink over CAN against the node behind firmware/core's CanByteLink: MockCanBus pairs
# and SocketCanBus over a socketpair (tests/linux/can_socketpair.hpp).
add_executable(ge_mcu_link_can_tests mcu_link_can_test.cpp)
target_link_libraries(ge_mcu_link_can_tests PRIVATE ge_hal_mcu ge_hal_mock ge_hal_linux
                      ge_firmware_sim gtest_main ge_warnings)
gtest_discover_tests(ge_mcu_link_can_tests PROPERTIES LABELS "firmware" DISCOVERY_MODE PRE_TEST)

# The real image in qemu-system-arm -M netduinoplus2 against McuLink over the termios
# serial port (qemu_firmware_test.cpp). Registered where firmware/ builds the image; exits
# 77 (skipped) when qemu-system-arm is not installed.
if(TARGET ge_firmware_image)
  add_executable(ge_firmware_qemu_tests qemu_firmware_test.cpp qemu_machine.cpp)
  target_link_libraries(ge_firmware_qemu_tests PRIVATE ge_hal_mcu ge_hal_linux gtest ge_warnings)
  target_compile_definitions(ge_firmware_qemu_tests PRIVATE
                             GE_FIRMWARE_ELF="${GE_FIRMWARE_IMAGE_ELF}")
  add_dependencies(ge_firmware_qemu_tests ge_firmware_image)
  add_test(NAME firmware_qemu_netduinoplus2 COMMAND ge_firmware_qemu_tests)
  # RUN_SERIAL: QEMU keeps one core busy for the whole run, which starves the real-time
  # virtual MCU bench (mcu_link_test.cpp) into spurious heartbeat time-outs on 2 cores.
  set_tests_properties(firmware_qemu_netduinoplus2 PROPERTIES LABELS "firmware"
                       SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)
endif()
