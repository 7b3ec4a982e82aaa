# Closed-loop walking scenarios (label scenario): the walking controller in lockstep with the
# MuJoCo simulator, judged by the simulator's ground truth.
add_executable(walking_probe walking_probe.cpp)
target_link_libraries(walking_probe PRIVATE stride_sim)
stride_target(walking_probe)
