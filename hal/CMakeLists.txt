# hal/: interfaces only (header-only target), and the implementations as sibling folders.
add_library(ge_hal INTERFACE)
target_include_directories(ge_hal INTERFACE ${CMAKE_SOURCE_DIR})
target_link_libraries(ge_hal INTERFACE ge_core)

# Scriptable fakes with fault injection, for tests (mock/README.md).
add_library(ge_hal_mock STATIC
  mock/fault_script.cpp
  mock/mock_camera.cpp
  mock/mock_can_bus.cpp
  mock/mock_gpio_line.cpp
  mock/mock_imu.cpp
  mock/mock_joystick.cpp
  mock/mock_motor_controller.cpp
  mock/mock_range_sensor_array.cpp
  mock/mock_serial_port.cpp
  mock/test_scene.cpp
)
target_link_libraries(ge_hal_mock PUBLIC ge_hal PRIVATE ge_warnings)

# Linux drivers and the simulated world, when present.
foreach(dir linux sim mcu)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
