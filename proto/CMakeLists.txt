# ge_proto: the wire protocol shared by host and firmware (README.md). Pure codecs, no I/O,
# no heap, no exceptions: the same sources build for the host and for arm-none-eabi.
add_library(ge_proto STATIC frame.cpp can_mapping.cpp golden_check.cpp)
target_include_directories(ge_proto PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ge_proto PRIVATE ge_warnings)
