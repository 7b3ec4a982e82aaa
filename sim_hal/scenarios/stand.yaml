# Posture hold for 10 s from a standing start: the pelvis must stay put.
duration_s: 10.0
seed: 1
start: standing
