# Posture hold from a standing start: the pelvis must stay put for 10 s.
duration_s: 10.0
seed: 1
start: standing
