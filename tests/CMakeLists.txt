# Test tiers (see tests/README.md). Each subfolder registers its tests with CTest and a
# LABEL naming its tier, so `ctest -L unit` runs one tier.
add_subdirectory(support)
add_subdirectory(unit)
add_subdirectory(hal)
if(GE_BUILD_APP)
  add_subdirectory(app)
endif()
# Tiers added by later issues, when present: sim (closed loop), kernel (real kernel in a
# VM), firmware (firmware/core on the host), fuzz (decoders of external bytes).
foreach(tier linux sim kernel firmware fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tier}/CMakeLists.txt)
    add_subdirectory(${tier})
  endif()
endforeach()
if(GE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
