# HIL fault drills (tests/hil/hil_drills.sh drives the timeline): armed and standing, released at
# 5 s; garbage on the bus (counted, ignored, then a burst faulted); the right bus taken down and up
# (fault, clean re-arm); l_knee's drive falls silent at 21 s (fault within 10 ms of the threshold,
# the robot lowered into the rope); it stays silent, so the next arm is refused naming it.
duration_s: 60.0
seed: 6
start: gantry
robot: ../../../firmware/robots/stride_biped/robot_hil.yaml
gantry: {release_s: 5.0, catch_height_m: 0.40, hang_height_m: 0.59}
faults:
  - {t_s: 21.0, kind: silent, joint: l_knee}
ground_truth: {decimation: 5}
