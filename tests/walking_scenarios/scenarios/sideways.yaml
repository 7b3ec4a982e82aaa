# 0.5 m to the left by side steps, facing forward: the left foot steps out 0.125 m, the right
# follows, four times (sole centres 0.325 m apart at the widest, within the stepping limits).
duration_s: 14.0
seed: 15
start: standing
walk:
  footsteps:
    - {side: left, x: 0.0, y: 0.225}
    - {side: right, x: 0.0, y: 0.025}
    - {side: left, x: 0.0, y: 0.35}
    - {side: right, x: 0.0, y: 0.15}
    - {side: left, x: 0.0, y: 0.475}
    - {side: right, x: 0.0, y: 0.275}
    - {side: left, x: 0.0, y: 0.60}
    - {side: right, x: 0.0, y: 0.40}
  step_duration_s: 0.8
  double_support_s: 0.2
  start_s: 2.0
