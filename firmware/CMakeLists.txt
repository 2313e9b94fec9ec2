# firmware/: core/ is portable and builds everywhere; board/<mcu>/ only for GE_TARGET=firmware;
# virtual/ (the virtual MCU, a host program over a pseudo-terminal) only on the host.
add_subdirectory(core)
if(GE_TARGET STREQUAL "firmware")
  add_subdirectory(board/stm32f405)
elseif(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/virtual/CMakeLists.txt)
  add_subdirectory(virtual)
endif()
