# Hanging in the gantry with the drives off; the firmware's start-up runs (enter motor mode, ramp
# to the standing posture over robot.yaml's posture_hold.ramp_time_s); the gantry releases at 3 s
# and the robot drops the last centimetre or two onto its feet. If it goes down, the safety rope
# catches it below 0.40 m.
duration_s: 8.0
seed: 2
start: gantry
gantry:
  release_s: 3.0
  catch_height_m: 0.40
  hang_height_m: 0.59   # feet ~1.5 cm above the floor once the knees are bent
