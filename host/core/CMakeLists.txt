add_library(ge_core STATIC did_you_mean.cpp stage_runner.cpp stage_stats.cpp)
target_include_directories(ge_core PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ge_core PUBLIC Threads::Threads PRIVATE ge_warnings)
