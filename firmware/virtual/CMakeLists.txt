# The virtual MCU (README.md): firmware/core on simulated peripherals, on the host.
add_library(ge_firmware_sim STATIC sim_peripherals.cpp)
target_link_libraries(ge_firmware_sim PUBLIC ge_firmware_core PRIVATE ge_warnings)

add_executable(ge_virtual_mcu virtual_mcu_main.cpp)
target_link_libraries(ge_virtual_mcu PRIVATE ge_firmware_sim ge_warnings util)
