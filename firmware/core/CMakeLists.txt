# ge_firmware_core: portable MCU logic (README.md). Builds for the host (tests, virtual MCU)
# and for arm-none-eabi (the board image) from the same sources.
add_library(ge_firmware_core STATIC
  can_link.cpp
  complementary_filter.cpp
  failsafe.cpp
  motor_control.cpp
  mpu6050.cpp
  node.cpp
  node_config.cpp
  ranger_scheduler.cpp
  speed_loop.cpp
)
target_include_directories(ge_firmware_core PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ge_firmware_core PUBLIC ge_proto PRIVATE ge_warnings)
