# comms tests. Every DDS test runs on its own domain (from the process id) over the loopback-only
# transports, so that tests side by side never hear each other.
#   unit      in-process: ring, conversions, config, validation and fuzz, the real-time hand-off
#             under a stalled publisher, bridge/listener loopback, the two-process test
#   vcan      the two-process test inside toolchain/vcan-run (user-mode Linux: lo + /dev/shm)
#   scenario  a lockstep walk whose telemetry a separate process records and checks
# Fast DDS 2.9 (Debian's build, statistics compiled in) deletes every DataReader's statistics
# part through a base class of another size, which AddressSanitizer reports as a
# new-delete-type-mismatch inside libfastrtps; only that check is switched off, for these tests.
set(STRIDE_COMMS_TEST_ENV "STRIDE_COMMS_TESTS=1")
if(STRIDE_SANITIZE)
  set(STRIDE_COMMS_TEST_ENV "ASAN_OPTIONS=new_delete_type_mismatch=0")
endif()

add_executable(comms_test_robot test_robot.cpp)
target_link_libraries(comms_test_robot PRIVATE stride_comms)
stride_target(comms_test_robot)

# Unit tests, in-process (Fast DDS on loopback where they need it).
add_executable(test_comms_unit
  bridge_loopback_test.cpp
  command_validation_test.cpp
  conversions_test.cpp
  dds_config_test.cpp
  listener_fuzz_test.cpp
  listener_test.cpp
  qos_test.cpp
  spsc_ring_test.cpp)
target_link_libraries(test_comms_unit PRIVATE stride_comms GTest::gtest_main)
target_compile_definitions(test_comms_unit
  PRIVATE STRIDE_ROBOT_YAML="${STRIDE_ROBOTS_DIR}/stride_biped/robot.yaml")
stride_target(test_comms_unit)
# One at a time: each test process picks its DDS domain from its pid, and two on one domain hear
# each other's commands (a listener test failed once next to another on two cores).
gtest_discover_tests(test_comms_unit
  PROPERTIES LABELS unit TIMEOUT 120 ENVIRONMENT "${STRIDE_COMMS_TEST_ENV}"
  RESOURCE_LOCK stride_dds_unit)

# The real-time hand-off: its own executable, because it replaces operator new (a per-thread
# allocation counter).
add_executable(test_comms_rt_handoff rt_handoff_test.cpp thread_alloc_counter.cpp)
target_link_libraries(test_comms_rt_handoff PRIVATE stride_comms GTest::gtest_main)
stride_target(test_comms_rt_handoff)
gtest_discover_tests(test_comms_rt_handoff
  PROPERTIES LABELS unit TIMEOUT 120 ENVIRONMENT "${STRIDE_COMMS_TEST_ENV}")

# The ROS 2 twins: comms/msg/*.msg say field for field what the IDL says, and the ROS 2 package
# around them (comms/ros2/stride_msgs) declares what they use.
add_test(NAME comms_msg_twins
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/msg_twins_test.py
          ${CMAKE_SOURCE_DIR}/comms/idl/stride_msgs.idl ${CMAKE_SOURCE_DIR}/comms/msg
          ${CMAKE_SOURCE_DIR}/comms/ros2/stride_msgs)
set_tests_properties(comms_msg_twins PROPERTIES LABELS unit TIMEOUT 60)

# stride-cmd's argument checks: the tool as a process, no robot (a line it lets through only looks
# for one, on a domain of its own).
add_executable(test_comms_stride_cmd_args stride_cmd_args_test.cpp)
target_link_libraries(test_comms_stride_cmd_args PRIVATE GTest::gtest_main)
target_compile_definitions(test_comms_stride_cmd_args PRIVATE STRIDE_CMD_EXE="$<TARGET_FILE:stride-cmd>")
add_dependencies(test_comms_stride_cmd_args stride-cmd)
stride_target(test_comms_stride_cmd_args)
gtest_discover_tests(test_comms_stride_cmd_args
  PROPERTIES LABELS unit TIMEOUT 120 ENVIRONMENT "${STRIDE_COMMS_TEST_ENV}"
  RESOURCE_LOCK stride_dds_unit)

# Processes: the stand-in robot, stride-record, stride-cmd, stride-echo on loopback.
add_executable(test_comms_two_process two_process_test.cpp)
target_link_libraries(test_comms_two_process PRIVATE GTest::gtest_main)
target_compile_definitions(test_comms_two_process
  PRIVATE STRIDE_COMMS_BIN_DIR="$<TARGET_FILE_DIR:stride-record>")
add_dependencies(test_comms_two_process comms_test_robot stride-record stride-cmd stride-echo)
stride_target(test_comms_two_process)
add_test(NAME comms_two_process COMMAND test_comms_two_process)
# The two tests that record a robot with stride-record (--fail-on-gap) never run side by side:
# next to each other on two cores the recorder fell behind and the writers' bounded histories
# overwrote samples it had not yet acknowledged (seen once in CI: single-sample gaps).
set_tests_properties(comms_two_process
  PROPERTIES LABELS unit TIMEOUT 180 ENVIRONMENT "${STRIDE_COMMS_TEST_ENV}"
  RESOURCE_LOCK stride_recorder)

if(NOT STRIDE_SANITIZE)
  # The same inside the vcan runner: user-mode Linux, one CPU, lo and a tmpfs /dev/shm.
  # UDP on 127.0.0.1 only (STRIDE_TEST_NO_SHM): inside user-mode Linux, Fast DDS's shared-memory
  # transport stops delivering after tens of seconds of the test's load (the host passes the same
  # test with it, for minutes); the loopback UDP path is the one checked here.
  add_test(NAME comms_two_process_vcan
    COMMAND ${STRIDE_TOOLCHAIN_DIR}/vcan-run -n 1 -- env STRIDE_TEST_ROBOT_RATE_HZ=20
            STRIDE_TEST_HISTORY_S=10 STRIDE_TEST_TIMEOUT_S=60 STRIDE_TEST_LIGHT=1
            STRIDE_TEST_NO_SHM=1 $<TARGET_FILE:test_comms_two_process>)
  set_tests_properties(comms_two_process_vcan PROPERTIES LABELS vcan TIMEOUT 600 RUN_SERIAL TRUE)
endif()

# A lockstep walk hosting the bridge, recorded by a separate stride-record and checked; then
# stride-plot draws it. Release builds (MuJoCo in lockstep, as the other scenario tests).
add_executable(test_comms_lockstep lockstep_telemetry_test.cpp)
target_link_libraries(test_comms_lockstep PRIVATE stride_comms stride_sim GTest::gtest_main)
target_compile_definitions(test_comms_lockstep PRIVATE
  STRIDE_COMMS_BIN_DIR="$<TARGET_FILE_DIR:stride-record>"
  STRIDE_COMMS_SCENARIO="${CMAKE_CURRENT_SOURCE_DIR}/scenarios/telemetry_walk.yaml")
add_dependencies(test_comms_lockstep stride-record)
stride_target(test_comms_lockstep)
gtest_discover_tests(test_comms_lockstep
  PROPERTIES LABELS scenario TIMEOUT 600 RESOURCE_LOCK stride_recorder)

if(NOT STRIDE_SANITIZE AND TARGET stride AND TARGET stride-sim)
  # The vcan demo commanded over Fast DDS: a footstep plan walks the robot, the simulator's
  # localization arrives over DDS, an e-stop damps it; recorded and drawn (tests/comms/hil).
  add_test(NAME comms_dds_hil
    COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/hil/rig_attempts.py
            --hostmon $<TARGET_FILE:stride-hostmon> --attempts 2 --
            ${STRIDE_TOOLCHAIN_DIR}/vcan-run -n 2 --
            bash ${CMAKE_CURRENT_SOURCE_DIR}/hil/dds_hil_test.sh ${CMAKE_BINARY_DIR}/bin
            ${CMAKE_CURRENT_BINARY_DIR}/dds_hil)
  # Inside user-mode Linux the localization stream, the recorder and stride-cmd share one slow CPU
  # with two real-time processes: robot_hil.yaml decimates the topics and keeps 10 s of history,
  # the localization stream keeps kStreamDepth estimates (comms/include/stride/comms/topics.hpp).
  set_tests_properties(comms_dds_hil PROPERTIES LABELS vcan TIMEOUT 900 RUN_SERIAL TRUE
                       SKIP_RETURN_CODE 77)
endif()
