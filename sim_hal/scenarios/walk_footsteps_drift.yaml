# A short footstep plan with localization and per-step drift (HRP-2: ~1 cm per step). Until the
# walking controller exists the posture-hold controller ignores the plan: this file keeps the
# schema exercised and is the template of the closed-loop walking tests.
duration_s: 8.0
seed: 4
start: standing
walk:
  footsteps:
    - {side: left, x: 0.10, y: 0.10, yaw: 0.0}
    - {side: right, x: 0.20, y: -0.10, yaw: 0.0}
    - {side: left, x: 0.30, y: 0.10, yaw: 0.0}
    - {side: right, x: 0.30, y: -0.10, yaw: 0.0}
  step_duration_s: 0.8
  double_support_s: 0.2
  start_s: 0.5
localization:
  frame: pelvis
  rate_hz: 16
  noise_m: 0.01
  noise_rad: 0.005
  outlier_rate: 0.02
  latency_s: 0.06
  dropouts: [[4.0, 5.0]]
drift:
  per_step_m: [0.01, 0.0]
  per_step_rad: 0.005
