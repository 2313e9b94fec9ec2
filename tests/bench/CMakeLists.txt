# Benchmarks: speed against the conventional or OpenCV way of the same work, in the same
# run. Not tests (nothing here passes or fails); scripts/bench runs them and prints medians
# and ratios.
find_package(benchmark REQUIRED)
if(NOT GE_OPENCV_FOUND)
  message(FATAL_ERROR "OpenCV (core, imgproc) not found: run ./scripts/setup, or configure with -DGE_BUILD_BENCH=OFF")
endif()

add_executable(ge_bench_ring ring_bench.cpp)
target_link_libraries(ge_bench_ring PRIVATE ge_core benchmark::benchmark ge_warnings)

add_executable(ge_bench_preprocess preprocess_bench.cpp)
target_link_libraries(ge_bench_preprocess PRIVATE ge_vision benchmark::benchmark ge::opencv_core
                      ge::opencv_imgproc ge_warnings)

add_executable(ge_bench_segmentation segmentation_bench.cpp)
target_link_libraries(ge_bench_segmentation PRIVATE ge_vision benchmark::benchmark ge::opencv_core
                      ge::opencv_imgproc ge_warnings)

# Projection + grid update vs warpPerspective + INTER_AREA + float log-odds (issue 5).
add_executable(ge_bench_grid grid_bench.cpp)
target_link_libraries(ge_bench_grid PRIVATE ge_mapping benchmark::benchmark ge::opencv_core
                      ge::opencv_imgproc ge_warnings)

# The simulator's renderer (issue 3: >= 200 frames/s at 320x240 on one core).
if(TARGET ge_hal_sim_yaml)
  add_executable(ge_bench_sim_render sim_render_bench.cpp)
  target_link_libraries(ge_bench_sim_render PRIVATE ge_hal_sim_yaml benchmark::benchmark ge_warnings)
endif()
