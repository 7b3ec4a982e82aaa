# Six steps of 0.1 m (world frame: the robot starts at the origin facing +x, feet at y = +-0.10 m),
# sent with `stride-cmd footsteps plan.yaml`.
step_duration_s: 0.8
double_support_s: 0.2
steps:
  - {side: left, x: 0.10, y: 0.10}
  - {side: right, x: 0.20, y: -0.10}
  - {side: left, x: 0.30, y: 0.10}
  - {side: right, x: 0.40, y: -0.10}
  - {side: left, x: 0.50, y: 0.10}
  - {side: right, x: 0.50, y: -0.10}
