# HIL (stride-sim vcan + stride on vcan0/vcan1): hanging in the gantry, drives off, until the
# firmware arms and ramps to the standing posture (firmware/scripts/walk_six_steps.yaml); the
# firmware then releases the hoist (robot_hil.yaml's gantry: a frame on vcan0); it walks six steps, stands and shuts down (damping lowers the robot into the
# rope, which catches it at 0.40 m, then it exits motor mode). The run is ended by the test once
# the firmware has exited (the report is written on SIGTERM).
duration_s: 60.0
seed: 5
start: gantry
robot: ../../../firmware/robots/stride_biped/robot_hil.yaml
# Released when the firmware says so (at the end of its arming), never by time.
gantry: {release_on_command: true, catch_height_m: 0.40, hang_height_m: 0.59}
ground_truth: {decimation: 5}
