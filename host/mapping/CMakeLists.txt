# Occupancy grid and sensor models: pure kernels (no OS, vendor or OpenCV header), built in
# every configuration including the cross builds.
add_library(ge_mapping STATIC camera_cells.cpp occupancy_grid.cpp visual_sonar.cpp world_map.cpp)
target_include_directories(ge_mapping PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ge_mapping PUBLIC ge_core ge_hal ge_vision PRIVATE ge_warnings)
target_compile_options(ge_mapping PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
