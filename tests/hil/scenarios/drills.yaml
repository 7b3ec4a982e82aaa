# HIL fault drills (tests/hil/drills.sh drives the timeline): armed and standing, released at
# 10 s; garbage on the bus (counted, ignored, then a burst faulted); the right bus taken down and up
# (fault, clean re-arm); l_knee's drive falls silent at 28 s (fault within 10 ms of the threshold,
# the robot lowered into the rope); it stays silent, so the next arm is refused naming it.
# Simulated time runs 0.5-7 s ahead of the firmware's (its start-up inside user-mode Linux; 7.0 s
# in one CI run, where a knee drill at 24 s fell into the re-arm's ramp): the re-arm after the bus
# drill (firmware 16.5 s, standing by 18.6 s) ends before 28 s of this clock while it runs up to
# 9 s ahead, the arm refused for l_knee (firmware 31 s) comes after it.
duration_s: 60.0
seed: 6
start: gantry
robot: ../../../firmware/robots/stride_biped/robot_hil.yaml
gantry: {release_s: 10.0, catch_height_m: 0.40, hang_height_m: 0.59}
faults:
  - {t_s: 28.0, kind: silent, joint: l_knee}
ground_truth: {decimation: 5}
