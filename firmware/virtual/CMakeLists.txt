# The virtual MCU (README.md): firmware/core on simulated peripherals, on the host.
add_library(ge_firmware_sim STATIC sim_peripherals.cpp)
target_link_libraries(ge_firmware_sim PUBLIC ge_firmware_core PRIVATE ge_warnings)

add_executable(ge_virtual_mcu virtual_mcu_main.cpp)
target_link_libraries(ge_virtual_mcu PRIVATE ge_firmware_sim ge_warnings util)

# The virtual MCU driven by the simulated world, in lockstep (world_mcu.hpp): the node on
# hal/sim's SimWorld, the host's McuLink over an in-process byte pipe.
add_library(ge_virtual_mcu_world STATIC world_mcu.cpp)
target_link_libraries(ge_virtual_mcu_world PUBLIC ge_firmware_sim ge_hal_mcu ge_hal_mock ge_hal_sim
                      PRIVATE ge_warnings)
