# Trajectory following (issue 8): 32 steps (31 strides of 0.12 m and the closing step, 0.8 s
# steps) with the drift of paper 001 (1 cm per step: 0.8 cm forward, 0.6 cm left, and 0.005 rad
# of yaw about the stance foot) and its localization: 16 Hz, 1 cm / 0.01 rad noise, 5 %
# outliers, 50 ms latency, a 2 s dropout. The walk ends at ~29 s; the rest is standing time for
# the final correction (up to three corrective pairs of steps, ~4 s each).
duration_s: 44.0
seed: 22
start: standing
walk:
  footsteps:
    - {side: left, x: 0.12, y: 0.10}
    - {side: right, x: 0.24, y: -0.10}
    - {side: left, x: 0.36, y: 0.10}
    - {side: right, x: 0.48, y: -0.10}
    - {side: left, x: 0.60, y: 0.10}
    - {side: right, x: 0.72, y: -0.10}
    - {side: left, x: 0.84, y: 0.10}
    - {side: right, x: 0.96, y: -0.10}
    - {side: left, x: 1.08, y: 0.10}
    - {side: right, x: 1.20, y: -0.10}
    - {side: left, x: 1.32, y: 0.10}
    - {side: right, x: 1.44, y: -0.10}
    - {side: left, x: 1.56, y: 0.10}
    - {side: right, x: 1.68, y: -0.10}
    - {side: left, x: 1.80, y: 0.10}
    - {side: right, x: 1.92, y: -0.10}
    - {side: left, x: 2.04, y: 0.10}
    - {side: right, x: 2.16, y: -0.10}
    - {side: left, x: 2.28, y: 0.10}
    - {side: right, x: 2.40, y: -0.10}
    - {side: left, x: 2.52, y: 0.10}
    - {side: right, x: 2.64, y: -0.10}
    - {side: left, x: 2.76, y: 0.10}
    - {side: right, x: 2.88, y: -0.10}
    - {side: left, x: 3.00, y: 0.10}
    - {side: right, x: 3.12, y: -0.10}
    - {side: left, x: 3.24, y: 0.10}
    - {side: right, x: 3.36, y: -0.10}
    - {side: left, x: 3.48, y: 0.10}
    - {side: right, x: 3.60, y: -0.10}
    - {side: left, x: 3.72, y: 0.10}
    - {side: right, x: 3.72, y: -0.10}
  step_duration_s: 0.8
  double_support_s: 0.2
  start_s: 2.0
localization:
  frame: pelvis
  rate_hz: 16
  noise_m: 0.01
  noise_rad: 0.01
  outlier_rate: 0.05
  latency_s: 0.05
  dropouts: [[12.0, 14.0]]
drift:
  per_step_m: [0.008, 0.006]
  per_step_rad: 0.005
