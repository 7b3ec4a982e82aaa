# The brisk walk with a robot that does not match its model: torso 10 % heavier, its CoM 1 cm
# forward. (Originally: a brisk walk: 16 steps, 0.20 m stride, 0.8 s steps (0.2 s double support, 0.6 s single
# support): 0.25 m/s.
duration_s: 18.0
seed: 17
start: standing
walk:
  footsteps:
    - {side: left, x: 0.20, y: 0.10}
    - {side: right, x: 0.40, y: -0.10}
    - {side: left, x: 0.60, y: 0.10}
    - {side: right, x: 0.80, y: -0.10}
    - {side: left, x: 1.00, y: 0.10}
    - {side: right, x: 1.20, y: -0.10}
    - {side: left, x: 1.40, y: 0.10}
    - {side: right, x: 1.60, y: -0.10}
    - {side: left, x: 1.80, y: 0.10}
    - {side: right, x: 2.00, y: -0.10}
    - {side: left, x: 2.20, y: 0.10}
    - {side: right, x: 2.40, y: -0.10}
    - {side: left, x: 2.60, y: 0.10}
    - {side: right, x: 2.80, y: -0.10}
    - {side: left, x: 3.00, y: 0.10}
    - {side: right, x: 3.00, y: -0.10}
  step_duration_s: 0.8
  double_support_s: 0.2
  start_s: 2.0
mismatch:
  mass_scale: {torso: 1.10}
  com_offset_m: {torso: [0.01, 0.0, 0.0]}
