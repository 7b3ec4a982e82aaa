# Closed-loop walking (label scenario): the walking controller through the firmware's cycle core
# and CAN HAL, in lockstep with the MuJoCo simulator, judged by the simulator's ground truth.
# Plus the adapter's unit tests (label unit), the allocation proof over 10 s of walking, the cycle
# benchmark and a tuning probe.
set(STRIDE_WALKING_TEST_DEFS
  STRIDE_ROBOTS_DIR="${STRIDE_ROBOTS_DIR}"
  STRIDE_WALKING_SCENARIOS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenarios")

add_executable(test_walking_scenarios walking_scenarios_test.cpp)
target_link_libraries(test_walking_scenarios PRIVATE stride_sim GTest::gtest_main)
target_compile_definitions(test_walking_scenarios PRIVATE ${STRIDE_WALKING_TEST_DEFS})
stride_target(test_walking_scenarios)
gtest_discover_tests(test_walking_scenarios PROPERTIES LABELS scenario TIMEOUT 600)

# Developer tool: a scenario's ground truth next to the controller's belief, as CSV.
add_executable(walking_probe walking_probe.cpp)
target_link_libraries(walking_probe PRIVATE stride_sim)
stride_target(walking_probe)
