add_library(ge_vision STATIC yuyv_preprocess.cpp floor_model.cpp floor_seeds.cpp morphology.cpp
                             region_fill.cpp decal_fill.cpp floor_segmenter.cpp segmentation_metrics.cpp
                             box_threshold.cpp negative_model.cpp)
target_include_directories(ge_vision PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ge_vision PRIVATE ge_warnings)
# The kernels rely on GCC's auto-vectoriser, which -O2 (RelWithDebInfo) leaves mostly off.
target_compile_options(ge_vision PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
