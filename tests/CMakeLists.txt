# Test tiers (see tests/README.md). Each subfolder registers its tests with CTest and a
# LABEL naming its tier, so `ctest -L unit` runs one tier.
add_subdirectory(support)
add_subdirectory(unit)
add_subdirectory(hal)
if(GE_BUILD_APP)
  add_subdirectory(app)
endif()
if(GE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
