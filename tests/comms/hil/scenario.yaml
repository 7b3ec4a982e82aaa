# The vcan demo driven over Fast DDS (tests/comms/hil/dds_hil_test.sh): tests/hil/scenarios/
# walk.yaml's gantry start, plus an external localization (pelvis, 10 Hz, 0.1 s latency) that
# stride-sim --dds publishes on rt/stride/cmd/localization_pose.
duration_s: 120.0
seed: 5
start: gantry
robot: ../../../firmware/robots/stride_biped/robot_hil.yaml
# Released when the firmware says so (at the end of its arming), never by time, as
# tests/hil/scenarios/walk.yaml: with Fast DDS to set up, the firmware has been measured to start
# 9 s after the simulator, which had let the robot down disarmed (then a tilt fault when it armed).
gantry: {release_on_command: true, catch_height_m: 0.40, hang_height_m: 0.59}
ground_truth: {decimation: 5}
localization:
  frame: pelvis
  rate_hz: 10
  noise_m: 0.005
  noise_rad: 0.002
  latency_s: 0.1
