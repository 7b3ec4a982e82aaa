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

add_executable(test_supervisor_unit
  black_box_test.cpp
  command_buffer_test.cpp
  descent_monitor_test.cpp
  json_text_test.cpp
  rt_loop_test.cpp
  script_test.cpp
  supervisor_test.cpp)
# The allocation counter (tests/hal) replaces operator new; fake_drives.hpp comes from tests/firmware.
target_include_directories(test_supervisor_unit PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../firmware)
target_link_libraries(test_supervisor_unit
  PRIVATE stride_firmware_runtime stride_test_alloc_counter GTest::gtest_main)
target_compile_definitions(test_supervisor_unit PRIVATE
  STRIDE_ROBOTS_DIR="${STRIDE_ROBOTS_DIR}"
  STRIDE_SCRIPTS_DIR="${CMAKE_SOURCE_DIR}/firmware/scripts")
stride_target(test_supervisor_unit)
gtest_discover_tests(test_supervisor_unit PROPERTIES LABELS unit TIMEOUT 120)

# The command line: a bad config or script exits 2 naming the key, before any bus is opened (no
# CAN needed: these run anywhere); the shipped configs and scripts pass --check.
set(STRIDE_CLI_TEST ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh)
add_test(NAME supervisor_cli
  COMMAND bash ${STRIDE_CLI_TEST} $<TARGET_FILE:stride> ${STRIDE_ROBOTS_DIR}/stride_biped
          ${CMAKE_SOURCE_DIR}/firmware/scripts ${CMAKE_CURRENT_BINARY_DIR}/cli)
set_tests_properties(supervisor_cli PROPERTIES LABELS unit TIMEOUT 60)

add_executable(test_supervisor_open_ground open_ground_fault_test.cpp open_ground_commands_test.cpp
  open_ground_gaits_test.cpp)
target_link_libraries(test_supervisor_open_ground PRIVATE stride_firmware_runtime stride_sim GTest::gtest_main)
target_compile_definitions(test_supervisor_open_ground PRIVATE STRIDE_ROBOTS_DIR="${STRIDE_ROBOTS_DIR}")
stride_target(test_supervisor_open_ground)
gtest_discover_tests(test_supervisor_open_ground TEST_FILTER "-DISABLED_Sweep/*"
  PROPERTIES LABELS scenario TIMEOUT 600)
# The limits swept (label long): a drive dying at phases across a walk, every leg joint, and each
# bus going down.
add_test(NAME supervisor_open_ground_dead_drive_sweep
  COMMAND test_supervisor_open_ground --gtest_also_run_disabled_tests --gtest_filter=DISABLED_Sweep/*)
set_tests_properties(supervisor_open_ground_dead_drive_sweep PROPERTIES LABELS long TIMEOUT 3600)
