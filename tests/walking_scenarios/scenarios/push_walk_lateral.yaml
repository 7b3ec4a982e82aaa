# A lateral push on the pelvis in the middle of a swing of a brisk walk (0.8 s steps: 0.2 s
# double support, 0.6 s single support): 105 N for 0.1 s = 10.5 N*s (0.34 N*s/kg of the 30.5 kg
# robot) toward the swing foot's side (+y) while the left foot swings (liftoff ~6.03 s) on the
# right. Step adjustment (ESCHER Eq. 5) moves the swing foot outward; without it the robot falls.
duration_s: 14.0
seed: 13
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
    - {side: right, x: 2.20, y: -0.10}
  step_duration_s: 0.8
  double_support_s: 0.2
  start_s: 2.0
pushes:
  - {t_s: 6.25, body: pelvis, force_N: [0.0, 105.0, 0.0], duration_s: 0.1}
