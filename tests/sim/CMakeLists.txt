# Sim tier: the simulated world (hal/sim) against analytic geometry, HMMR eq. 11 and its
# own contracts; world files and the lockstep pipeline where the program is built. Label
# "sim". Kept small (160x120 frames, a few frames per scenario) so the tier stays fast under
# the sanitizers and qemu.
add_executable(ge_sim_tests sim_geometry_test.cpp sim_sensors_test.cpp sim_base_test.cpp
               sim_camera_test.cpp)
target_link_libraries(ge_sim_tests PRIVATE ge_hal_sim ge_alloc_guard gtest_main ge_warnings)
gtest_discover_tests(ge_sim_tests PROPERTIES LABELS "sim" DISCOVERY_MODE PRE_TEST
                     DISCOVERY_TIMEOUT 60)

if(TARGET ge_hal_sim_yaml AND TARGET ge_app)
  add_executable(ge_sim_app_tests sim_world_file_test.cpp sim_pipeline_test.cpp
                                  sim_ground_features_test.cpp)
  target_link_libraries(ge_sim_app_tests PRIVATE ge_hal_sim_yaml ge_app ge_alloc_guard gtest_main
                        ge_warnings)
  gtest_discover_tests(ge_sim_app_tests PROPERTIES LABELS "sim" DISCOVERY_MODE PRE_TEST
                       DISCOVERY_TIMEOUT 60)
endif()

# `groundeye sim` is byte-reproducible from its seed.
if(TARGET groundeye)
  add_test(NAME Sim.TwoRunsWithOneSeedWriteTheSameDigest
           COMMAND ${CMAKE_COMMAND} -DGROUNDEYE=$<TARGET_FILE:groundeye>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/digest-out -P ${CMAKE_CURRENT_SOURCE_DIR}/same_digest.cmake)
  set_tests_properties(Sim.TwoRunsWithOneSeedWriteTheSameDigest PROPERTIES LABELS "sim")
endif()

# Issue 5: the grid stage against the simulated world, and the distance figures (Lin et al.
# Table I setup) that `groundeye sim` reports in metrics.json "distance".
if(TARGET ge_app)
  add_executable(ge_sim_mapping_tests sim_grid_test.cpp sim_distance_test.cpp)
  target_link_libraries(ge_sim_mapping_tests PRIVATE ge_app ge_alloc_guard gtest_main ge_warnings)
  gtest_discover_tests(ge_sim_mapping_tests PROPERTIES LABELS "sim" DISCOVERY_MODE PRE_TEST
                       DISCOVERY_TIMEOUT 60)
endif()
