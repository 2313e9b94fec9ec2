# HAL tier: the mock implementations of hal/ against their documented behaviour
# (hal/mock/README.md). Real drivers against fakes join this folder with the driver issue.
add_executable(ge_hal_mock_tests
  mock_camera_test.cpp
  mock_can_bus_test.cpp
  mock_fault_script_test.cpp
  mock_gpio_line_test.cpp
  mock_imu_test.cpp
  mock_joystick_test.cpp
  mock_motor_controller_test.cpp
  mock_range_sensor_array_test.cpp
  mock_serial_port_test.cpp
  mock_test_scene_test.cpp
)
target_link_libraries(ge_hal_mock_tests PRIVATE ge_hal_mock ge_alloc_guard gtest_main ge_warnings)
gtest_discover_tests(ge_hal_mock_tests PROPERTIES LABELS "hal" DISCOVERY_MODE PRE_TEST)
