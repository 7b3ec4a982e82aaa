# Hardware-in-the-loop on virtual CAN (label vcan; release builds only: sanitizer runtimes abort
# inside user-mode Linux). `stride-sim vcan` and `stride --script` run as separate processes on
# vcan0/vcan1 (robot_hil.yaml: 250 Hz, two buses) with stride-canlog recording every frame in
# candump's -L format; hil_check.py judges the run from the simulator's ground truth, the
# firmware's report and that log.
#   hil_walk    from the gantry: arm, ramp, stand, six steps with the walking controller, stand,
#               shut down; never falls; every drive commanded once per cycle (within 2 % of 250 Hz)
#   hil_drills  garbage frames (counted, ignored, a burst faulted), vcan1 down and up (fault, clean
#               re-arm), a drive falling silent (damping within 10 ms of the threshold), not dropped
# Each runs alone: it runs in real time, and a busy CPU next to user-mode Linux makes it fall behind.
# Each runs under rig_attempts.py: a failure while stride-hostmon saw the host itself stall (a
# virtual machine's steal time, 0.1-0.8 s stalls on this project's CI machines), or while the
# firmware's loop woke 10 ms late inside the guest, is run again, once (two attempts: on a machine
# that never keeps time the three HIL tests take 12 min of CI to be skipped with three). Within a
# run, a deadline missed while the guest itself stalled (hil_run.sh's monitor inside it), or while
# the firmware waited for a simulator period that ran long, is not held against the firmware.
# The rig's bus recorder: candump's -L format at a fraction of candump's system calls. candump reads
# one frame per system call; at ~60 us per call inside user-mode Linux on this project's CI machine
# it kept 111-195 of the 250 commands per second per drive in a HIL walk (70000 frames dropped),
# while stride-canlog's batched reads kept all of them.
add_executable(stride-canlog tools/stride_canlog.cpp)
target_link_libraries(stride-canlog PRIVATE stride_hal)
stride_target(stride-canlog)
# What real time the host itself gave while a rig ran: a firmware failure on a stalled host is
# inconclusive and run again (rig_attempts.py).
add_executable(stride-hostmon tools/stride_hostmon.cpp)
target_link_libraries(stride-hostmon PRIVATE Threads::Threads)
stride_target(stride-hostmon)

if(NOT STRIDE_SANITIZE AND TARGET stride AND TARGET stride-sim AND TARGET stride-canlog)
  foreach(mode walk drills)
    add_test(NAME hil_${mode}
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/rig_attempts.py
              --hostmon $<TARGET_FILE:stride-hostmon> --attempts 2 --
              ${STRIDE_TOOLCHAIN_DIR}/vcan-run -n 2 --
              bash ${CMAKE_CURRENT_SOURCE_DIR}/hil_test.sh ${mode} ${CMAKE_BINARY_DIR}/bin
              ${CMAKE_CURRENT_BINARY_DIR}/${mode})
    set_tests_properties(hil_${mode} PROPERTIES LABELS vcan TIMEOUT 600 RUN_SERIAL TRUE
                         SKIP_RETURN_CODE 77)
  endforeach()
endif()

# The HIL tests' bus recorder writes what candump writes: same frames, same text, same stamps.
if(NOT STRIDE_SANITIZE AND TARGET stride-canlog)
  add_test(NAME hil_canlog_matches_candump
    COMMAND ${STRIDE_TOOLCHAIN_DIR}/vcan-run -n 1 --
            bash ${CMAKE_CURRENT_SOURCE_DIR}/canlog_matches_candump.sh ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(hil_canlog_matches_candump PROPERTIES LABELS vcan TIMEOUT 180)
endif()

# hil_check.py's deadline verdict: misses during the guest's own stalls against the others.
add_test(NAME hil_check_deadline_verdict
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_hil_check.py)
set_tests_properties(hil_check_deadline_verdict PROPERTIES LABELS unit TIMEOUT 120)

# rig_attempts.py's verdicts (a stand-in monitor; no vcan, no real time).
add_test(NAME rig_attempts_verdicts
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_rig_attempts.py)
set_tests_properties(rig_attempts_verdicts PROPERTIES LABELS unit TIMEOUT 120)
