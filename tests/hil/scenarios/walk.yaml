# HIL (stride-sim vcan + stride on vcan0/vcan1): hanging in the gantry, drives off, until the
# firmware arms and ramps to the standing posture (firmware/scripts/walk_six_steps.yaml); released
# at 10 s; the firmware walks six steps, stands and shuts down (damping lowers the robot into the
# rope, which catches it at 0.40 m, then it exits motor mode). The run is ended by the test once
# the firmware has exited (the report is written on SIGTERM).
duration_s: 60.0
seed: 5
start: gantry
robot: ../../../firmware/robots/stride_biped/robot_hil.yaml
# Released at 10 s: the firmware starts a few seconds after the simulator (3-6 s inside user-mode
# Linux, where loading it and locking its memory is slow), and must be armed and standing first.
gantry: {release_s: 10.0, catch_height_m: 0.40, hang_height_m: 0.59}
ground_truth: {decimation: 5}
