# Six steps of 15 cm in 1.2 s steps (0.4 s double support), then standing: the walk whose
# telemetry a separate process records in tests/comms/lockstep_telemetry_test.cpp. No drift, no
# model mismatch, no localization: the estimate should follow the simulator closely.
duration_s: 12.0
seed: 7
start: standing
walk:
  footsteps:
    - {side: left, x: 0.15, y: 0.10}
    - {side: right, x: 0.30, y: -0.10}
    - {side: left, x: 0.45, y: 0.10}
    - {side: right, x: 0.60, y: -0.10}
    - {side: left, x: 0.75, y: 0.10}
    - {side: right, x: 0.75, y: -0.10}
  step_duration_s: 1.2
  double_support_s: 0.4
  start_s: 1.0
