add_library(ge_vision STATIC yuyv_preprocess.cpp)
target_include_directories(ge_vision PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ge_vision PRIVATE ge_warnings)
