# Planner kernels (host/nav) against brute-force references, and the planner in closed loop
# with the simulated base (hal/sim physics only, no camera).
ge_unit_test(ge_nav_tests
  inflation_astar_test.cpp
  reactive_test.cpp
  footprint_sweep_test.cpp
  kinematics_test.cpp
  planner_test.cpp
  closed_loop_test.cpp
)
target_link_libraries(ge_nav_tests PRIVATE ge_nav ge_hal_sim)
