# Test support: the allocation guard. An OBJECT library, so its replacement allocation
# functions are always linked into the test program, even if a test never names them.
add_library(ge_alloc_guard OBJECT alloc_guard.cpp)
target_include_directories(ge_alloc_guard PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ge_alloc_guard PUBLIC gtest PRIVATE ge_warnings)
