# Robot file loading and validation (host/app/robot_config.hpp). GE_ROBOTS_DIR points at the
# shipped robot files; the test lists the folder when it runs, so a new file is tested
# without touching this file.
add_executable(ge_config_tests robot_config_test.cpp)
target_link_libraries(ge_config_tests PRIVATE ge_config gmock gtest_main ge_warnings)
target_compile_definitions(ge_config_tests
                           PRIVATE GE_ROBOTS_DIR="${CMAKE_SOURCE_DIR}/host/app/robots")
gtest_discover_tests(ge_config_tests PROPERTIES LABELS "unit" DISCOVERY_MODE PRE_TEST)
