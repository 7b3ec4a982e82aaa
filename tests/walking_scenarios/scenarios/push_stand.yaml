# Standing, then one push on the pelvis for 0.1 s at 3.5 s (after the 2.5 s start-up: the blend
# from the posture hold and the recentring). The standing push tests (standing_push_test.cpp)
# replace the push with one of 8 directions and the impulse under test; the robot must recover
# (COMAN balance recovery: compliant attitude, one or two steps) and stand again by the end.
duration_s: 7.0
seed: 17
start: standing
pushes:
  - {t_s: 3.5, body: pelvis, force_N: [107.0, 0.0, 0.0], duration_s: 0.1}
