# hal tests. Unit tests (label unit) run anywhere, sanitizers included. The vcan tests need CAN
# sockets: they run through toolchain/vcan-run (user-mode Linux on this project's CI machines, a
# network namespace where the host has vcan), release builds only because sanitizer runtimes
# abort inside user-mode Linux.
add_library(stride_test_alloc_counter OBJECT alloc_counter.cpp)
target_include_directories(stride_test_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
stride_target(stride_test_alloc_counter)

add_executable(test_hal_unit
  can_bus_test.cpp
  in_process_can_test.cpp
  mit_protocol_test.cpp
  sensor_protocol_test.cpp
  gantry_protocol_test.cpp)
# The allocation counter replaces global operator new; an object library so that it always links.
target_link_libraries(test_hal_unit PRIVATE stride_hal stride_test_alloc_counter GTest::gtest_main)
stride_target(test_hal_unit)
gtest_discover_tests(test_hal_unit PROPERTIES LABELS unit)

if(NOT STRIDE_SANITIZE)
  add_executable(test_socketcan_vcan socketcan_vcan_test.cpp vcan_tools.cpp)
  target_link_libraries(test_socketcan_vcan
    PRIVATE stride_hal stride_test_alloc_counter GTest::gtest_main)
  stride_target(test_socketcan_vcan)
  add_test(NAME hal_socketcan_vcan
    COMMAND ${STRIDE_TOOLCHAIN_DIR}/vcan-run -n 2 -- $<TARGET_FILE:test_socketcan_vcan>)
  set_tests_properties(hal_socketcan_vcan PROPERTIES LABELS vcan TIMEOUT 300)
endif()

# The demo (toolchain/demo's main job) on a bare vcan, playing the drives itself: exits 0 only when
# every command was answered.
if(NOT STRIDE_SANITIZE AND TARGET stride-can-demo)
  add_test(NAME hal_can_demo_vcan
    COMMAND ${STRIDE_TOOLCHAIN_DIR}/vcan-run -n 1 -- $<TARGET_FILE:stride-can-demo> vcan0 --cycles 200)
  set_tests_properties(hal_can_demo_vcan PROPERTIES LABELS vcan TIMEOUT 120)
endif()
