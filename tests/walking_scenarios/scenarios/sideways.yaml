# 0.5 m to the left by side steps: a velocity command (0.1 m/s for 5 s), facing forward.
duration_s: 14.0
seed: 15
start: standing
walk:
  velocity: {vx: 0.0, vy: 0.1, wz: 0.0, duration_s: 5.0}
  start_s: 2.0
