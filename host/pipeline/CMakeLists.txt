add_library(ge_pipeline STATIC capture_stage.cpp preprocess_stage.cpp segment_stage.cpp seed_lane.cpp
                               grid_stage.cpp sink_stage.cpp)
target_include_directories(ge_pipeline PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ge_pipeline PUBLIC ge_core ge_vision ge_mapping ge_hal PRIVATE ge_warnings)
