# MCU link driver (mcu_link.hpp): hal::RangeSensorArray, Imu and MotorController over a
# hal::SerialPort, on the shared proto/ codec.
add_library(ge_hal_mcu STATIC mcu_link.cpp)
target_link_libraries(ge_hal_mcu PUBLIC ge_hal ge_proto PRIVATE ge_warnings)
