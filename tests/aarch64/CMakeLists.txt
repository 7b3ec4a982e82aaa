# Tests on the target ISA (issue 9 line 2): in a cross build for aarch64 (the `aarch64` preset,
# toolchain/aarch64.cmake) the unit tests of hal/ and control/ (the walking modules included) and
# the allocation-free-cycle tests run as aarch64 binaries under qemu-aarch64, label `aarch64`:
#   ctest --preset aarch64          (toolchain/test builds just STRIDE_AARCH64_TEST_TARGETS)
# One ctest per executable: CMAKE_CROSSCOMPILING_EMULATOR puts qemu in front of each. Their
# per-case twins from gtest_discover_tests (label unit) are there too, for the whole cross build.
if(NOT (CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$"))
  return()
endif()

# control/'s unit tests (tests/control, tests/walking: the modules, their allocation tests)
# register themselves in STRIDE_CONTROL_UNIT_TESTS, so a new one runs here too.
get_property(stride_control_tests GLOBAL PROPERTY STRIDE_CONTROL_UNIT_TESTS)
set(stride_aarch64_tests
  test_hal_unit                          # hal/: CAN bus, in-process CAN, MIT and sensor protocols
  ${stride_control_tests}                # control/
  test_firmware_alloc)                   # the cycle (HAL read/write, controller, CycleCore)
if(TARGET test_walking_controller_loop_checked)
  list(APPEND stride_aarch64_tests test_walking_controller_loop_checked)
endif()
set(stride_present)
foreach(t ${stride_aarch64_tests})
  if(TARGET ${t})
    list(APPEND stride_present ${t})
  endif()
endforeach()
set(STRIDE_AARCH64_TEST_TARGETS ${stride_present} CACHE INTERNAL
    "Executables the aarch64 tests run (toolchain/test builds these only)")
add_custom_target(stride_aarch64_tests DEPENDS ${stride_present})

# First: every one of them is an AArch64 ELF (e_machine 183), or none of them runs.
set(stride_files)
foreach(t ${stride_present})
  list(APPEND stride_files $<TARGET_FILE:${t}>)
endforeach()
add_test(NAME aarch64.isa
  COMMAND ${CMAKE_COMMAND} "-DFILES=${stride_files}" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_isa.cmake)
set_tests_properties(aarch64.isa PROPERTIES LABELS aarch64 FIXTURES_SETUP stride_aarch64_isa)

foreach(t ${stride_present})
  add_test(NAME aarch64.${t} COMMAND ${t} --gtest_brief=1 ${stride_args_${t}})
  set_tests_properties(aarch64.${t} PROPERTIES LABELS aarch64 TIMEOUT 900
    FIXTURES_REQUIRED stride_aarch64_isa
    # A test that ran nothing must not pass.
    FAIL_REGULAR_EXPRESSION "\\[  PASSED  \\] 0 tests")
endforeach()
