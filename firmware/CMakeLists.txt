# firmware/: core/ is portable and builds everywhere; board/<mcu>/ only for GE_TARGET=firmware;
# virtual/ (the virtual MCU, a host program over a pseudo-terminal) only on the host.
add_subdirectory(core)
if(GE_TARGET STREQUAL "firmware")
  add_subdirectory(board/stm32f405)
  return()
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/virtual/CMakeLists.txt)
  add_subdirectory(virtual)
endif()

# The board image, built from the host configuration too (target ge_firmware_image), so
# the host's CTest run can boot it in QEMU (tests/firmware/qemu_firmware_test.cpp). A
# separate CMake build of this same tree with the arm-none-eabi toolchain, rebuilt on every
# build (the sub-build's own dependency scan makes that cheap). Only where the toolchain
# is installed, and not in the cross builds (their tests run under qemu-user).
option(GE_BUILD_FIRMWARE_IMAGE "Build the MCU image from the host configuration" ON)
find_program(GE_ARM_NONE_EABI_GXX arm-none-eabi-g++)
if(GE_BUILD_FIRMWARE_IMAGE AND GE_ARM_NONE_EABI_GXX AND NOT CMAKE_CROSSCOMPILING)
  include(ExternalProject)
  set(image_dir ${CMAKE_BINARY_DIR}/firmware-image)
  set(GE_FIRMWARE_IMAGE_ELF ${image_dir}/firmware/board/stm32f405/groundeye_fw.elf
      CACHE INTERNAL "The MCU image built by ge_firmware_image")
  ExternalProject_Add(ge_firmware_image
    SOURCE_DIR ${CMAKE_SOURCE_DIR}
    BINARY_DIR ${image_dir}
    CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${CMAKE_SOURCE_DIR}/toolchains/arm-none-eabi.cmake
               -DGE_TARGET=firmware -DCMAKE_BUILD_TYPE=MinSizeRel -DGE_WERROR=${GE_WERROR}
    BUILD_ALWAYS ON
    INSTALL_COMMAND ""
    BUILD_BYPRODUCTS ${GE_FIRMWARE_IMAGE_ELF})
elseif(NOT CMAKE_CROSSCOMPILING)
  unset(GE_FIRMWARE_IMAGE_ELF CACHE)
  message(STATUS "firmware image not built here (no arm-none-eabi-g++ or GE_BUILD_FIRMWARE_IMAGE "
                 "off): the QEMU firmware test is not registered")
endif()
