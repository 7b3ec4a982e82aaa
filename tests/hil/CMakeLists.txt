# Hardware-in-the-loop on virtual CAN (label vcan; release builds only: sanitizer runtimes abort
# inside user-mode Linux). `stride-sim vcan` and `stride --script` run as separate processes on
# vcan0/vcan1 (robot_hil.yaml: 250 Hz, two buses) with candump recording every frame; hil_check.py
# judges the run from the simulator's ground truth, the firmware's report and the candump log.
#   hil_walk    from the gantry: arm, ramp, stand, six steps with the walking controller, stand,
#               shut down; never falls; every drive commanded once per cycle (within 2 % of 250 Hz)
#   hil_drills  garbage frames (counted, ignored, a burst faulted), vcan1 down and up (fault, clean
#               re-arm), a drive falling silent (damping within 10 ms of the threshold), not dropped
# Each runs alone: it runs in real time, and a busy CPU next to user-mode Linux makes it fall behind.
# The rig's bus recorder: candump's -L format at a fraction of candump's system calls.
add_executable(stride-canlog tools/stride_canlog.cpp)
target_link_libraries(stride-canlog PRIVATE stride_hal)
stride_target(stride-canlog)

if(NOT STRIDE_SANITIZE AND TARGET stride AND TARGET stride-sim AND TARGET stride-canlog)
  foreach(mode walk drills)
    add_test(NAME hil_${mode}
      COMMAND ${STRIDE_TOOLCHAIN_DIR}/vcan-run -n 2 --
              bash ${CMAKE_CURRENT_SOURCE_DIR}/hil_test.sh ${mode} ${CMAKE_BINARY_DIR}/bin
              ${CMAKE_CURRENT_BINARY_DIR}/${mode})
    set_tests_properties(hil_${mode} PROPERTIES LABELS vcan TIMEOUT 240 RUN_SERIAL TRUE)
  endforeach()
endif()
