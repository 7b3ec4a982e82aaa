# Unit tests of the control library. KDL (orocos-kdl + kdl_parser) is a test-only reference.
find_package(orocos_kdl REQUIRED)
# Debian's kdl_parserConfig.cmake drags in ROS 2's ament (Python) through `urdf`: find the
# library and header directly instead. The shared library carries its own dependencies.
find_library(STRIDE_KDL_PARSER_LIBRARY kdl_parser REQUIRED)
find_path(STRIDE_KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp REQUIRED)

set(STRIDE_BIPED_URDF ${STRIDE_ROBOTS_DIR}/stride_biped/robot.urdf)

add_library(stride_control_kdl_reference INTERFACE)
target_include_directories(stride_control_kdl_reference SYSTEM INTERFACE
  ${orocos_kdl_INCLUDE_DIRS} ${STRIDE_KDL_PARSER_INCLUDE_DIR})
target_link_libraries(stride_control_kdl_reference INTERFACE
  ${STRIDE_KDL_PARSER_LIBRARY} ${orocos_kdl_LIBRARIES} urdfdom::urdfdom_model)

# A test executable against one build of the control library (`lib`), its test names prefixed.
function(stride_control_test_against lib prefix name)
  add_executable(${name} ${ARGN})
  stride_target(${name})
  target_link_libraries(${name} PRIVATE ${lib} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE STRIDE_BIPED_URDF="${STRIDE_BIPED_URDF}")
  gtest_discover_tests(${name} TEST_PREFIX "${prefix}" PROPERTIES LABELS unit)
endfunction()

# Test names start with "control.": `ctest -R '^control[.]'` selects this directory.
function(stride_control_test name)
  stride_control_test_against(stride_control "control." ${name} ${ARGN})
  # Every control/ unit test also runs on the target ISA (tests/aarch64).
  set_property(GLOBAL APPEND PROPERTY STRIDE_CONTROL_UNIT_TESTS ${name})
endfunction()

stride_control_test(test_robot_model test_robot_model.cpp)
target_link_libraries(test_robot_model PRIVATE stride_control_kdl_reference)

stride_control_test(test_leg_ik test_leg_ik.cpp)
stride_control_test(test_stance_reach test_stance_reach.cpp)

# The walking controller's own modules: foot wrench, fall detector, whole-body reference, state
# estimator.
stride_control_test(test_walking_control test_walking_control.cpp)

# The weight support the supervisor's damping carries (statics read back through the legs).
stride_control_test(test_weight_support test_weight_support.cpp)

# The model CoM's error learnt from a standing robot's measured ZMP (the weight support uses it).
stride_control_test(test_com_offset_estimator test_com_offset_estimator.cpp)

# Step adjustment (ESCHER Eq. 5): deadband, sector, stepping limits.
stride_control_test(test_step_adjustment test_step_adjustment.cpp)

# The controller's whole step() in a kinematic closed loop: toe-off, and (Debug, where the
# control library defines EIGEN_RUNTIME_NO_MALLOC) Eigen's malloc check around every step. No
# allocator interposer, so it runs with the sanitizers too.
stride_control_test(test_walking_controller_loop test_walking_controller_loop.cpp)
# The same test against the control library built with assertions and Eigen's malloc check on
# (control/CMakeLists.txt): the release build CI runs proves no Eigen temporary in the step too.
if(TARGET stride_control_checked)
  stride_control_test_against(stride_control_checked "control.checked."
    test_walking_controller_loop_checked test_walking_controller_loop.cpp)
endif()

# Counts malloc calls by interposing the allocator: incompatible with the sanitizers' own.
if(NOT STRIDE_SANITIZE)
  stride_control_test(test_control_alloc test_control_alloc.cpp)
endif()

if(STRIDE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_model bench_model.cpp)
  stride_target(bench_model)
  target_link_libraries(bench_model PRIVATE stride_control stride_control_kdl_reference benchmark::benchmark)
  target_compile_definitions(bench_model PRIVATE STRIDE_BIPED_URDF="${STRIDE_BIPED_URDF}")
endif()

# COMAN balance recovery (issue 7): compliant attitude control (A3), the disturbance vector and
# S1/S2 machine (A1), the one-or-two-step strategy (A2).
stride_control_test(test_attitude_compliance test_attitude_compliance.cpp)
stride_control_test(test_stepping_strategy test_stepping_strategy.cpp)
