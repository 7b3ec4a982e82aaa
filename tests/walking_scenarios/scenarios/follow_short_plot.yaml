# Trajectory following (issue 8), short: what stride-plot's picture of a corrected run is tested
# on (trajectory_plot_test.py). 12 steps of 0.12 m with paper 001's drift (1 cm per step, and
# 0.005 rad of yaw) and its localization (16 Hz, 1 cm / 0.01 rad noise, 5 % outliers, 50 ms
# latency). The walk ends at ~12 s; the rest is standing time for a final correction.
duration_s: 17.0
seed: 7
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
    - {side: right, x: 1.32, y: -0.10}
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
drift:
  per_step_m: [0.008, 0.006]
  per_step_rad: 0.005
