# Simulator tests.
#   unit      the drive model, model loading, scenario parsing, AHRS, localization, report (fast,
#             sanitizer builds too)
#   scenario  closed-loop MuJoCo runs in lockstep with the firmware's cycle core (release)
#   vcan      `stride-sim vcan` as a process on vcan0/vcan1, through toolchain/vcan-run
set(STRIDE_SIM_TEST_DEFS
  STRIDE_ROBOTS_DIR="${STRIDE_ROBOTS_DIR}"
  STRIDE_SIM_EXE="$<TARGET_FILE:stride-sim>"
  STRIDE_ROBOT_YAML="${STRIDE_ROBOTS_DIR}/stride_biped/robot.yaml")

add_executable(test_sim_unit
  components_test.cpp
  drive_test.cpp
  model_test.cpp
  scenario_test.cpp)
target_link_libraries(test_sim_unit PRIVATE stride_sim GTest::gtest_main)
target_compile_definitions(test_sim_unit PRIVATE ${STRIDE_SIM_TEST_DEFS})
add_dependencies(test_sim_unit stride-sim)  # the command-line tests run it
stride_target(test_sim_unit)
gtest_discover_tests(test_sim_unit PROPERTIES LABELS unit TIMEOUT 120)

add_executable(test_sim_scenario closed_loop_test.cpp)
# The allocation counter (tests/hal) replaces operator new for this executable.
target_link_libraries(test_sim_scenario PRIVATE stride_sim stride_test_alloc_counter GTest::gtest_main)
target_compile_definitions(test_sim_scenario PRIVATE ${STRIDE_SIM_TEST_DEFS})
stride_target(test_sim_scenario)
gtest_discover_tests(test_sim_scenario PROPERTIES LABELS scenario TIMEOUT 600)

# Every shipped example scenario runs to its end through the command line.
file(GLOB STRIDE_SIM_EXAMPLES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/sim_hal/scenarios/*.yaml)
foreach(example ${STRIDE_SIM_EXAMPLES})
  get_filename_component(name ${example} NAME_WE)
  if(name MATCHES "^vcan")
    continue()  # real-time scenarios for the vcan mode
  endif()
  add_test(NAME sim_example_${name}
    COMMAND stride-sim scenario ${example} --report ${CMAKE_CURRENT_BINARY_DIR}/example_${name}.json)
  set_tests_properties(sim_example_${name} PROPERTIES LABELS scenario TIMEOUT 600)
endforeach()

if(NOT STRIDE_SANITIZE)
  add_executable(test_sim_vcan sim_vcan_test.cpp)
  target_link_libraries(test_sim_vcan PRIVATE stride_hal GTest::gtest_main)
  target_compile_definitions(test_sim_vcan PRIVATE ${STRIDE_SIM_TEST_DEFS})
  add_dependencies(test_sim_vcan stride-sim)
  stride_target(test_sim_vcan)
  add_test(NAME sim_vcan
    COMMAND ${STRIDE_TOOLCHAIN_DIR}/vcan-run -n 2 -- $<TARGET_FILE:test_sim_vcan>)
  # Alone: it runs in real time, and a busy CPU next to user-mode Linux makes it fall behind.
  set_tests_properties(sim_vcan PROPERTIES LABELS vcan TIMEOUT 300 RUN_SERIAL TRUE)
endif()

# `stride-sim stepping-map` draws the COMAN stepping strategy's decision map (Fig. 3) to a PNG.
# Debian's python3 (toolchain/setup installs python3-matplotlib for it), whatever else is on PATH.
add_test(NAME sim.stepping_map_png
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/stepping_map_png_test.py
          $<TARGET_FILE:stride-sim> ${CMAKE_CURRENT_BINARY_DIR}/stepping_map)
set_tests_properties(sim.stepping_map_png PROPERTIES LABELS unit TIMEOUT 120)
