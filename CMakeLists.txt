cmake_minimum_required(VERSION 3.25)
project(groundeye VERSION 0.1.0 LANGUAGES C CXX)

# What to build. "host" is the Linux process with its tests; "firmware" is the MCU image
# (toolchains/arm-none-eabi.cmake). Cross host builds (aarch64, armhf) build the libraries
# and unit tests only, since the target's third-party -dev packages are not installed.
set(GE_TARGET "host" CACHE STRING "host | firmware")
set_property(CACHE GE_TARGET PROPERTY STRINGS host firmware)
option(GE_WERROR "Treat warnings as errors" ON)
option(GE_BUILD_APP "Build the groundeye program (needs yaml-cpp, CLI11, OpenCV)" ON)
option(GE_BUILD_TESTS "Build the tests" ON)
option(GE_BUILD_BENCH "Build the benchmarks (needs Google Benchmark, OpenCV)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(GE_CCACHE ccache)
if(GE_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER ${GE_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${GE_CCACHE})
endif()

# Warnings for the project's own targets (not for third-party code built alongside).
add_library(ge_warnings INTERFACE)
target_compile_options(ge_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion -Wno-psabi)
if(GE_WERROR)
  target_compile_options(ge_warnings INTERFACE -Werror)
endif()

if(GE_TARGET STREQUAL "firmware")
  # proto/ (shared wire protocol) and firmware/ build here when present; without them this
  # configuration only proves the arm-none-eabi toolchain works.
  foreach(dir proto firmware)
    if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/CMakeLists.txt)
      add_subdirectory(${dir})
    endif()
  endforeach()
  return()
endif()

find_package(Threads REQUIRED)

# 32-bit targets (armhf): 64-bit file offsets and inode numbers, or stat()/readdir() fail with
# EOVERFLOW on large filesystems (and always under qemu-user on a 64-bit host).
if(CMAKE_SIZEOF_VOID_P EQUAL 4)
  add_compile_definitions(_FILE_OFFSET_BITS=64)
endif()

# OpenCV: Debian splits it per module and ships OpenCVConfig.cmake only with the
# libopencv-dev meta-package (which pulls in Qt, ~1.9 GB), so find the modules we use
# directly. Defines GE_OPENCV_FOUND and an imported target ge::opencv_<module> per module.
function(ge_find_opencv)
  find_path(GE_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
  set(found TRUE)
  foreach(module IN LISTS ARGN)
    find_library(GE_OPENCV_${module}_LIBRARY opencv_${module})
    if(GE_OPENCV_INCLUDE_DIR AND GE_OPENCV_${module}_LIBRARY)
      if(NOT TARGET ge::opencv_${module})
        add_library(ge::opencv_${module} UNKNOWN IMPORTED GLOBAL)
        set_target_properties(ge::opencv_${module} PROPERTIES
          IMPORTED_LOCATION ${GE_OPENCV_${module}_LIBRARY}
          INTERFACE_SYSTEM_INCLUDE_DIRECTORIES ${GE_OPENCV_INCLUDE_DIR}
          INTERFACE_INCLUDE_DIRECTORIES ${GE_OPENCV_INCLUDE_DIR})
      endif()
    else()
      set(found FALSE)
    endif()
  endforeach()
  set(GE_OPENCV_FOUND ${found} PARENT_SCOPE)
endfunction()
ge_find_opencv(core imgproc imgcodecs videoio calib3d)

add_subdirectory(host/core)
if(EXISTS ${CMAKE_SOURCE_DIR}/proto/CMakeLists.txt)
  add_subdirectory(proto)
endif()
if(EXISTS ${CMAKE_SOURCE_DIR}/firmware/CMakeLists.txt)
  add_subdirectory(firmware)  # firmware/core builds for the host too, for its tests
endif()
add_subdirectory(host/vision)
foreach(dir mapping nav)
  if(EXISTS ${CMAKE_SOURCE_DIR}/host/${dir}/CMakeLists.txt)
    add_subdirectory(host/${dir})
  endif()
endforeach()
add_subdirectory(hal)
add_subdirectory(host/pipeline)
if(GE_BUILD_APP)
  add_subdirectory(host/app)
endif()

if(GE_BUILD_TESTS)
  enable_testing()
  # GoogleTest is built from Debian's libgtest-dev sources so that sanitizer and cross
  # builds get an instrumented, target-native copy (nothing is vendored).
  set(GE_GTEST_SOURCE_DIR /usr/src/googletest CACHE PATH "GoogleTest sources")
  if(NOT EXISTS ${GE_GTEST_SOURCE_DIR}/CMakeLists.txt)
    message(FATAL_ERROR "GoogleTest sources not found in ${GE_GTEST_SOURCE_DIR}: run ./scripts/setup "
                        "(installs googletest), or set GE_GTEST_SOURCE_DIR.")
  endif()
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  set(BUILD_GMOCK ON CACHE BOOL "" FORCE)
  add_subdirectory(${GE_GTEST_SOURCE_DIR} ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL SYSTEM)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
