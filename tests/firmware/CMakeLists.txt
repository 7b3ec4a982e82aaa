# firmware tests (label unit): config loading and validation, bus load, the CAN robot HAL over the
# in-process wire, the cycle core and the posture-hold controller.
add_executable(test_firmware_unit
  bus_load_test.cpp
  can_robot_hal_test.cpp
  config_test.cpp
  cycle_core_test.cpp
  cycle_timing_test.cpp
  posture_hold_test.cpp
  yaml_reader_test.cpp)
target_link_libraries(test_firmware_unit PRIVATE stride_firmware_core GTest::gtest_main)
target_compile_definitions(test_firmware_unit PRIVATE STRIDE_ROBOTS_DIR="${STRIDE_ROBOTS_DIR}")
stride_target(test_firmware_unit)
gtest_discover_tests(test_firmware_unit PROPERTIES LABELS unit)

# Allocation test: its own executable because it replaces malloc & co. for the whole process.
# Sanitizer runtimes own malloc themselves, so there the interposer is left out and the test skips.
add_executable(test_firmware_alloc alloc_test.cpp)
if(NOT STRIDE_SANITIZE)
  target_sources(test_firmware_alloc PRIVATE malloc_counter.cpp)
  target_compile_definitions(test_firmware_alloc PRIVATE STRIDE_MALLOC_COUNTER=1)
endif()
target_link_libraries(test_firmware_alloc PRIVATE stride_firmware_core GTest::gtest_main)
target_compile_definitions(test_firmware_alloc PRIVATE STRIDE_ROBOTS_DIR="${STRIDE_ROBOTS_DIR}")
stride_target(test_firmware_alloc)
gtest_discover_tests(test_firmware_alloc PROPERTIES LABELS unit)

# The command-line checker: the shipped configs pass, a broken one fails naming its key.
add_test(NAME firmware_config_check_shipped
  COMMAND stride-config-check ${STRIDE_ROBOTS_DIR}/stride_biped/robot.yaml
          ${STRIDE_ROBOTS_DIR}/stride_biped/robot_1khz.yaml)
add_test(NAME firmware_config_check_bad
  COMMAND stride-config-check ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_robot.yaml)
set_tests_properties(firmware_config_check_shipped PROPERTIES LABELS unit)
set_tests_properties(firmware_config_check_bad PROPERTIES LABELS unit WILL_FAIL TRUE)
add_test(NAME firmware_config_check_bad_names_key
  COMMAND stride-config-check ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_robot.yaml)
set_tests_properties(firmware_config_check_bad_names_key PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "joints\\[0\\]\\.ranges\\.kp_max: must be > kp_min")
