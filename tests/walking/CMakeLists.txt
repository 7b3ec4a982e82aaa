# Unit tests of the walking modules of the control library: footsteps and stepping limits, the
# footstep queue, the DCM planner, swing trajectory, DCM stabilizer, CoP admittance, walking FSM.
function(stride_walking_test name)
  add_executable(${name} ${ARGN})
  stride_target(${name})
  target_link_libraries(${name} PRIVATE stride_control GTest::gtest_main)
  gtest_discover_tests(${name} PROPERTIES LABELS unit)
  # Every control/ unit test also runs on the target ISA (tests/aarch64).
  set_property(GLOBAL APPEND PROPERTY STRIDE_CONTROL_UNIT_TESTS ${name})
endfunction()

stride_walking_test(test_walking
  test_convex_polygon.cpp
  test_stepping_limits.cpp
  test_footstep_queue.cpp
  test_dcm_planner.cpp
  test_swing_trajectory.cpp
  test_dcm_stabilizer.cpp
  test_cop_admittance.cpp
  test_walking_fsm.cpp)

# Trajectory following from localization (issue 8): pose history, gate, Algorithm 1's pieces,
# the CoM's cubic (Eq. 6, 7).
stride_walking_test(test_trajectory_following test_trajectory_following.cpp
  test_com_correction.cpp)

# Counts malloc calls by interposing the allocator: incompatible with the sanitizers' own.
if(NOT STRIDE_SANITIZE)
  stride_walking_test(test_walking_alloc test_walking_alloc.cpp)
endif()

# COMAN's swaying experiment (issue 7, paper 002 Sec. V): the waist sway reference.
stride_walking_test(test_waist_sway test_waist_sway.cpp)
