# Supervisor tests.
#   unit      command buffer, script format, black box, the supervisor's state machine and every
#             fault on fake drives, allocation-free cycles, the `stride` command line
#   scenario  the supervisor in lockstep with the MuJoCo simulator: arming from the gantry and the
#             fault drills, judged by the simulator's ground truth (release builds are fast enough)
add_executable(test_supervisor_lockstep lockstep_test.cpp)
target_link_libraries(test_supervisor_lockstep PRIVATE stride_firmware_runtime stride_sim GTest::gtest_main)
target_compile_definitions(test_supervisor_lockstep PRIVATE STRIDE_ROBOTS_DIR="${STRIDE_ROBOTS_DIR}")
stride_target(test_supervisor_lockstep)
gtest_discover_tests(test_supervisor_lockstep PROPERTIES LABELS scenario TIMEOUT 600)
