# Mapping kernels against double references (issue 5): the camera-cell lookup table, the
# fixed-point log-odds grid (saturation, scrolling, sonar cones), the visual sonar, the lens
# distortion of the start-up geometry against the simulator's camera model, low obstacles
# (a cone passing over an echo does not clear it), obstacle feature points, and no
# allocation over 1000 steady-state frames.
ge_unit_test(ge_mapping_tests camera_cells_test.cpp occupancy_grid_test.cpp
             sonar_model_test.cpp visual_sonar_test.cpp lens_distortion_test.cpp
             mapping_alloc_test.cpp low_obstacle_test.cpp feature_points_test.cpp)
target_link_libraries(ge_mapping_tests PRIVATE ge_mapping ge_hal_sim)

# The map export files (host/app, OpenCV and the program's libraries): not in cross builds.
if(TARGET ge_app)
  ge_unit_test(ge_map_files_tests map_files_test.cpp)
  target_link_libraries(ge_map_files_tests PRIVATE ge_app)
endif()

# The grid stage with its channels and rings (host/pipeline), as the pipeline runs it.
ge_unit_test(ge_grid_stage_tests grid_stage_test.cpp)
target_link_libraries(ge_grid_stage_tests PRIVATE ge_pipeline)

# The world map the local grid feeds for long runs: merging while driving, coarser cells,
# cells off the map, zero allocations over many merges, bad configurations.
ge_unit_test(ge_world_map_tests world_map_test.cpp)
target_link_libraries(ge_world_map_tests PRIVATE ge_mapping)
