# host/nav: planners, behaviours, kinematics (README.md). Standard library, host/core and the
# hal/ interfaces only, so it builds in the cross builds too.
add_library(ge_nav STATIC
  astar.cpp
  footprint_sweep.cpp
  inflation.cpp
  planner.cpp
  polar_histogram.cpp
  track_kinematics.cpp
)
target_link_libraries(ge_nav PUBLIC ge_core ge_hal PRIVATE ge_warnings)
