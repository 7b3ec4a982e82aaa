# For `stride-sim vcan`: the robot hangs in the gantry, drives off, waiting for the firmware
# process to start it up; released after 10 s, caught if it falls.
duration_s: 60.0
seed: 6
start: gantry
gantry: {release_s: 10.0, catch_height_m: 0.40, hang_height_m: 0.59}
