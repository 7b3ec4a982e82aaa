# Closed-loop walking (label scenario): the walking controller through the firmware's cycle core
# and CAN HAL, in lockstep with the MuJoCo simulator, judged by the simulator's ground truth.
# Plus the adapter's unit tests (label unit), the allocation proof over 10 s of walking, the cycle
# benchmark and a tuning probe.
set(STRIDE_WALKING_TEST_DEFS
  STRIDE_ROBOTS_DIR="${STRIDE_ROBOTS_DIR}"
  STRIDE_WALKING_SCENARIOS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenarios")

# A GoogleTest executable over the lockstep simulator, with the scenario and robot directories.
function(stride_scenario_test target)
  add_executable(${target} ${ARGN})
  target_link_libraries(${target} PRIVATE stride_sim GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE ${STRIDE_WALKING_TEST_DEFS})
  stride_target(${target})
endfunction()

stride_scenario_test(test_walking_scenarios walking_scenarios_test.cpp)
gtest_discover_tests(test_walking_scenarios PROPERTIES LABELS scenario TIMEOUT 600)

# Trajectory following from localization (issue 8): closed vs open loop under drift.
stride_scenario_test(test_trajectory_following_scenarios trajectory_following_test.cpp)
gtest_discover_tests(test_trajectory_following_scenarios PROPERTIES LABELS scenario TIMEOUT 600)

add_executable(test_walking_adapter walking_adapter_test.cpp)
target_link_libraries(test_walking_adapter PRIVATE stride_firmware_core GTest::gtest_main)
target_compile_definitions(test_walking_adapter PRIVATE ${STRIDE_WALKING_TEST_DEFS})
stride_target(test_walking_adapter)
gtest_discover_tests(test_walking_adapter PROPERTIES LABELS unit)

# Developer tool: a scenario's ground truth next to the controller's belief, as CSV.
add_executable(walking_probe walking_probe.cpp)
target_link_libraries(walking_probe PRIVATE stride_sim)
stride_target(walking_probe)

# Allocation proof: its own executable, because the firmware tests' malloc interposer replaces
# malloc & co. for the whole process. Left out with the sanitizers (they own malloc): it skips.
stride_scenario_test(test_walking_scenario_alloc walking_alloc_test.cpp)
if(NOT STRIDE_SANITIZE)
  target_sources(test_walking_scenario_alloc PRIVATE ${CMAKE_SOURCE_DIR}/tests/firmware/malloc_counter.cpp)
  target_include_directories(test_walking_scenario_alloc PRIVATE ${CMAKE_SOURCE_DIR}/tests/firmware)
  target_compile_definitions(test_walking_scenario_alloc PRIVATE STRIDE_MALLOC_COUNTER=1)
endif()
gtest_discover_tests(test_walking_scenario_alloc PROPERTIES LABELS scenario TIMEOUT 300)

if(STRIDE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  # One run for the issue's numbers: the full cycle and, on the same machine at the same time,
  # the model's FK + Jacobians + CoM against KDL (tests/control/bench_model.cpp, without its main).
  add_executable(bench_cycle bench_cycle.cpp ${CMAKE_SOURCE_DIR}/tests/control/bench_model.cpp)
  target_include_directories(bench_cycle PRIVATE ${CMAKE_SOURCE_DIR}/tests/control)
  target_link_libraries(bench_cycle PRIVATE stride_sim stride_control_kdl_reference
                        benchmark::benchmark)
  target_compile_definitions(bench_cycle PRIVATE ${STRIDE_WALKING_TEST_DEFS} STRIDE_BENCH_NO_MAIN
                             STRIDE_BIPED_URDF="${STRIDE_ROBOTS_DIR}/stride_biped/robot.urdf")
  stride_target(bench_cycle)
endif()

# Standing push recovery (COMAN balance recovery, issue 7): 8 directions at the required impulse
# (label scenario) and the limit sweeps (label long, never in CI).
stride_scenario_test(test_standing_push standing_push_test.cpp)
gtest_discover_tests(test_standing_push TEST_FILTER "*/StandingPush.*:StandingPushMechanism.*"
  PROPERTIES LABELS scenario TIMEOUT 600)
gtest_discover_tests(test_standing_push TEST_FILTER "*/StandingPushLimit.*" TEST_PREFIX "long."
  PROPERTIES LABELS long TIMEOUT 7200)

# Walking push recovery (ESCHER step adjustment, issue 7): 16 cases (left/right/forward/backward
# x mid-swing/double support x left/right swing) at the required impulse and the push only step
# adjustment survives (label scenario); the limit sweeps (label long, never in CI).
stride_scenario_test(test_walking_push walking_push_test.cpp)
gtest_discover_tests(test_walking_push TEST_FILTER "*/WalkingPush.*:WalkingPushMechanism.*"
  PROPERTIES LABELS scenario TIMEOUT 900)
gtest_discover_tests(test_walking_push TEST_FILTER "*/WalkingPushLimit.*" TEST_PREFIX "long."
  PROPERTIES LABELS long TIMEOUT 7200)

# Trajectory following's picture (issue 8): a short corrected lockstep run, its trace beside the
# report checked against the scenario, drawn by stride-plot (python3-matplotlib, python3-yaml).
if(TARGET stride-sim)
  add_test(NAME trajectory_plot
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/trajectory_plot_test.py
            ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/follow_short_plot.yaml
            ${CMAKE_CURRENT_BINARY_DIR}/trajectory_plot)
  set_tests_properties(trajectory_plot PROPERTIES LABELS scenario TIMEOUT 600)
endif()

# COMAN's swaying waist experiment (issue 7, paper 002 Table I): a moderate sway withstood with
# the shipped mu (label scenario); the largest amplitude per mu (label long, never in CI).
stride_scenario_test(test_swaying swaying_test.cpp)
gtest_discover_tests(test_swaying TEST_FILTER "Swaying.*" PROPERTIES LABELS scenario TIMEOUT 600)
gtest_discover_tests(test_swaying TEST_FILTER "*/SwayingLimit.*" TEST_PREFIX "long."
  PROPERTIES LABELS long TIMEOUT 7200)
