# Unit tier: kernels against float references, the runtime spine, the stages.
# Built for every preset, including the cross builds (run under qemu there).
function(ge_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ge_alloc_guard gtest_main ge_warnings)
  gtest_discover_tests(${name} PROPERTIES LABELS "unit" DISCOVERY_MODE PRE_TEST
                       DISCOVERY_TIMEOUT 60)
endfunction()

ge_unit_test(ge_core_tests spsc_ring_test.cpp latest_value_test.cpp frame_pool_test.cpp
             stage_stats_test.cpp stage_runner_test.cpp result_clock_test.cpp
             alloc_guard_test.cpp)
target_link_libraries(ge_core_tests PRIVATE ge_core)

ge_unit_test(ge_vision_tests yuyv_preprocess_test.cpp)
target_link_libraries(ge_vision_tests PRIVATE ge_vision)

# Against OpenCV as the reference, where OpenCV is installed (not in the cross builds).
if(GE_OPENCV_FOUND)
  ge_unit_test(ge_vision_opencv_tests yuyv_preprocess_opencv_test.cpp)
  target_link_libraries(ge_vision_opencv_tests PRIVATE ge_vision ge::opencv_core ge::opencv_imgproc)
endif()

ge_unit_test(ge_pipeline_tests pipeline_stages_test.cpp)
target_link_libraries(ge_pipeline_tests PRIVATE ge_pipeline ge_hal_mock)

ge_unit_test(ge_segmentation_tests floor_segmentation_test.cpp)
target_link_libraries(ge_segmentation_tests PRIVATE ge_vision)
ge_unit_test(ge_vision_kernels_tests vision_kernels_test.cpp)
target_link_libraries(ge_vision_kernels_tests PRIVATE ge_vision)
ge_unit_test(ge_box_threshold_tests box_threshold_test.cpp)
target_link_libraries(ge_box_threshold_tests PRIVATE ge_vision)
ge_unit_test(ge_negative_model_tests negative_model_test.cpp)
target_link_libraries(ge_negative_model_tests PRIVATE ge_vision)

ge_unit_test(ge_segment_stage_tests segment_stage_test.cpp)
target_link_libraries(ge_segment_stage_tests PRIVATE ge_pipeline ge_hal_mock)

# Areas with their own test lists (each folder owns its CMakeLists.txt).
foreach(area mapping nav)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
