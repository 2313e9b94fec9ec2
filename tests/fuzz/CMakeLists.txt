# Fuzz tier: the frame decoder and CAN reassembler (frame_decoder_fuzz.cpp).
#  - In the normal (GCC) build: a replay driver over generated inputs, as a ctest test.
#  - Standalone with clang: the libFuzzer binary, -fsanitize=fuzzer,address,undefined:
#      cmake -S tests/fuzz -B build/fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++
#      cmake --build build/fuzz
#      build/fuzz/ge_frame_decoder_fuzz -max_total_time=25 -max_len=600 build/fuzz/corpus
cmake_minimum_required(VERSION 3.25)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(groundeye_fuzz LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  get_filename_component(GE_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "the libFuzzer build needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_executable(ge_frame_decoder_fuzz frame_decoder_fuzz.cpp ${GE_ROOT}/proto/frame.cpp
                 ${GE_ROOT}/proto/can_mapping.cpp)
  target_include_directories(ge_frame_decoder_fuzz PRIVATE ${GE_ROOT})
  target_compile_options(ge_frame_decoder_fuzz PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined
                         -fno-sanitize-recover=undefined -Wall -Wextra -Werror)
  target_link_options(ge_frame_decoder_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/corpus)
  return()
endif()

add_executable(ge_frame_decoder_fuzz_replay frame_decoder_fuzz.cpp replay_main.cpp)
target_link_libraries(ge_frame_decoder_fuzz_replay PRIVATE ge_proto ge_warnings)
add_test(NAME frame_decoder_fuzz_replay COMMAND ge_frame_decoder_fuzz_replay)
set_tests_properties(frame_decoder_fuzz_replay PROPERTIES LABELS "fuzz")
