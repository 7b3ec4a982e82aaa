# A straight walk of 15 steps at 0.8 s (0.2 s double support, 0.6 s single support), 0.2 m per
# step, for the walking push tests (walking_push_test.cpp): they add one push on the pelvis for
# 0.1 s, timed from the ground-truth liftoffs and touchdowns of this walk run without a push (the
# run is deterministic for the seed, so the pushed run is the same walk up to the push). No push
# here. The duration leaves ~4 s after the last touchdown to stand still again.
duration_s: 20.0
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
    - {side: right, x: 2.40, y: -0.10}
    - {side: left, x: 2.60, y: 0.10}
    - {side: right, x: 2.80, y: -0.10}
    - {side: left, x: 2.80, y: 0.10}
  step_duration_s: 0.8
  double_support_s: 0.2
  start_s: 2.0
