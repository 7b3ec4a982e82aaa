# Trajectory following (issue 8, Moulard et al. BioRob 2012 Sec. V): the paper's 2.5 m walk in
# about 40 s (18 strides of 0.14 m, 2 s steps: 0.6 s double support, 1.4 s single support, then
# the closing step), with a drift of 1 cm per step in x and y and 0.005 rad in yaw (the per-step
# drift of HRP-2, paper 001) and the localization of paper 001: 16 Hz, 1 cm / 0.01 rad noise, 5 %
# outliers, 50 ms latency, a 2 s dropout. The walk ends at ~41 s; the rest is standing time for
# the final correction (corrective pairs of steps when the standing error exceeds its threshold).
duration_s: 60.0
seed: 21
start: standing
walk:
  footsteps:
    - {side: left, x: 0.14, y: 0.10}
    - {side: right, x: 0.28, y: -0.10}
    - {side: left, x: 0.42, y: 0.10}
    - {side: right, x: 0.56, y: -0.10}
    - {side: left, x: 0.70, y: 0.10}
    - {side: right, x: 0.84, y: -0.10}
    - {side: left, x: 0.98, y: 0.10}
    - {side: right, x: 1.12, y: -0.10}
    - {side: left, x: 1.26, y: 0.10}
    - {side: right, x: 1.40, y: -0.10}
    - {side: left, x: 1.54, y: 0.10}
    - {side: right, x: 1.68, y: -0.10}
    - {side: left, x: 1.82, y: 0.10}
    - {side: right, x: 1.96, y: -0.10}
    - {side: left, x: 2.10, y: 0.10}
    - {side: right, x: 2.24, y: -0.10}
    - {side: left, x: 2.38, y: 0.10}
    - {side: right, x: 2.52, y: -0.10}
    - {side: left, x: 2.52, y: 0.10}
  step_duration_s: 2.0
  double_support_s: 0.6
  start_s: 2.0
localization:
  frame: pelvis
  rate_hz: 16
  noise_m: 0.01
  noise_rad: 0.01
  outlier_rate: 0.05
  latency_s: 0.05
  dropouts: [[20.0, 22.0]]
drift:
  per_step_m: [0.008, 0.006]
  per_step_rad: 0.005
