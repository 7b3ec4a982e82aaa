# Walk to a goal 2 m ahead and 0.5 m to the left, arriving turned 0.5 rad (turn-walk-turn).
duration_s: 30.0
seed: 16
start: standing
walk:
  goal: {x: 2.0, y: 0.5, yaw: 0.5}
  start_s: 2.0
