# comms tests. Every DDS test runs on its own domain (from the process id) over the loopback-only
# transports, so that tests side by side never hear each other.
#   unit      in-process: ring, conversions, config, validation and fuzz, the real-time hand-off
#             under a stalled publisher, bridge/listener loopback, the two-process test
#   vcan      the two-process test inside toolchain/vcan-run (user-mode Linux: lo + /dev/shm)
#   scenario  a lockstep walk whose telemetry a separate process records and checks
add_executable(comms_test_robot test_robot.cpp)
target_link_libraries(comms_test_robot PRIVATE stride_comms)
stride_target(comms_test_robot)
