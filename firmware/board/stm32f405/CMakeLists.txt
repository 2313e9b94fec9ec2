# The STM32F405 image: ELF + BIN, with a size gate (64 KiB flash, 16 KiB static RAM).
enable_language(ASM)
set(GE_FLASH_BUDGET 65536 CACHE STRING "Flash budget of the firmware image, bytes")
set(GE_RAM_BUDGET 16384 CACHE STRING "Static RAM budget (data + bss + stack), bytes")
set(GE_FIRMWARE_BUILD_ID 0x00000001 CACHE STRING "Build id reported in Hello")

add_executable(groundeye_fw startup.cpp drivers.cpp main.cpp)
target_link_libraries(groundeye_fw PRIVATE ge_firmware_core ge_warnings)
target_compile_definitions(groundeye_fw PRIVATE GE_FIRMWARE_BUILD_ID=${GE_FIRMWARE_BUILD_ID})
target_link_options(groundeye_fw PRIVATE -T${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld -nostartfiles
                    -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/groundeye_fw.map)
set_target_properties(groundeye_fw PROPERTIES SUFFIX ".elf"
                      LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld)
add_custom_command(TARGET groundeye_fw POST_BUILD
  COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:groundeye_fw> ${CMAKE_CURRENT_BINARY_DIR}/groundeye_fw.bin
  COMMAND ${CMAKE_COMMAND} -DGE_SIZE=${CMAKE_SIZE} -DGE_ELF=$<TARGET_FILE:groundeye_fw>
          -DGE_FLASH_BUDGET=${GE_FLASH_BUDGET} -DGE_RAM_BUDGET=${GE_RAM_BUDGET}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_size.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/groundeye_fw.bin
  COMMENT "groundeye_fw: BIN and size budget")
