# A 90 degree turn in place: the goal is the start position facing +y.
duration_s: 14.0
seed: 14
start: standing
walk:
  goal: {x: 0.0, y: 0.0, yaw: 1.5707963}
  start_s: 2.0
