# ESCHER's walking test (Hopkins et al., Humanoids 2015, Sec. VI-A): 8 steps, 0.15 m stride,
# 2.0 s steps with 0.6 s double support (1.4 s single support).
duration_s: 24.0
seed: 12
start: standing
walk:
  footsteps:
    - {side: left, x: 0.15, y: 0.10}
    - {side: right, x: 0.30, y: -0.10}
    - {side: left, x: 0.45, y: 0.10}
    - {side: right, x: 0.60, y: -0.10}
    - {side: left, x: 0.75, y: 0.10}
    - {side: right, x: 0.90, y: -0.10}
    - {side: left, x: 1.05, y: 0.10}
    - {side: right, x: 1.05, y: -0.10}
  step_duration_s: 2.0
  double_support_s: 0.6
  start_s: 2.0
