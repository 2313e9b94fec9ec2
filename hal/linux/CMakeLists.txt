# hal/linux/: the Linux drivers (README.md). The only folder that includes <linux/...>,
# <modbus.h> and <gpiod.h>.
#
# ge_hal_linux needs only the kernel's uAPI headers and libc, so it builds everywhere,
# including the cross builds. The drivers on third-party libraries build only where the
# library is found (the cross builds have no target libmodbus/libgpiod): ge_hal_modbus
# (ZLAC8015D over libmodbus) and ge_hal_gpiod (libgpiod 1.6 lines).
add_library(ge_hal_linux STATIC
  socketcan_bus.cpp
  odrive_can_protocol.cpp
  odrive_motor_controller.cpp
  odrive_sim.cpp
  zlac8015d_registers.cpp
  termios_serial_port.cpp
  witmotion_parser.cpp
  witmotion_imu.cpp
  v4l2_camera.cpp
  hcsr04_echo_timer.cpp
  hcsr04_array.cpp
  linux_joystick.cpp
)
target_link_libraries(ge_hal_linux PUBLIC ge_hal Threads::Threads PRIVATE ge_warnings)

find_path(GE_MODBUS_INCLUDE_DIR modbus.h PATH_SUFFIXES modbus)
find_library(GE_MODBUS_LIBRARY modbus)
if(GE_MODBUS_INCLUDE_DIR AND GE_MODBUS_LIBRARY)
  add_library(ge_hal_modbus STATIC modbus_rtu_link.cpp zlac_motor_controller.cpp)
  target_include_directories(ge_hal_modbus SYSTEM PUBLIC ${GE_MODBUS_INCLUDE_DIR})
  target_link_libraries(ge_hal_modbus PUBLIC ge_hal_linux ${GE_MODBUS_LIBRARY} PRIVATE ge_warnings)
endif()

find_path(GE_GPIOD_INCLUDE_DIR gpiod.h)
find_library(GE_GPIOD_LIBRARY gpiod)
if(GE_GPIOD_INCLUDE_DIR AND GE_GPIOD_LIBRARY)
  add_library(ge_hal_gpiod STATIC gpiod_line.cpp hcsr04_gpiod_rangers.cpp)
  target_include_directories(ge_hal_gpiod SYSTEM PUBLIC ${GE_GPIOD_INCLUDE_DIR})
  target_link_libraries(ge_hal_gpiod PUBLIC ge_hal_linux ${GE_GPIOD_LIBRARY} PRIVATE ge_warnings)
endif()

# MJPEG decoding on libjpeg-turbo without per-frame allocation (libjpeg_mjpeg_decoder.*):
# ge_hal_jpeg, only where libjpeg is found (V4l2Camera takes any MjpegDecoder).
find_path(GE_JPEG_INCLUDE_DIR jpeglib.h)
find_library(GE_JPEG_LIBRARY jpeg)
if(GE_JPEG_INCLUDE_DIR AND GE_JPEG_LIBRARY)
  add_library(ge_hal_jpeg STATIC libjpeg_mjpeg_decoder.cpp)
  target_include_directories(ge_hal_jpeg SYSTEM PUBLIC ${GE_JPEG_INCLUDE_DIR})
  target_link_libraries(ge_hal_jpeg PUBLIC ge_hal_linux ${GE_JPEG_LIBRARY} PRIVATE ge_warnings)
  # One file: nothing to batch, and inside a unity file GCC flags State's anonymous-namespace
  # Arena members (-Wsubobject-linkage).
  set_target_properties(ge_hal_jpeg PROPERTIES UNITY_BUILD OFF)
endif()
