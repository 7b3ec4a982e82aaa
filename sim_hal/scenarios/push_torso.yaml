# A sideways and a forward shove on the torso while standing (6 N·s and 8 N·s impulses).
duration_s: 6.0
seed: 3
start: standing
pushes:
  - {t_s: 1.0, body: torso, force_N: [0.0, 60.0, 0.0], duration_s: 0.1}
  - {t_s: 3.0, body: torso, force_N: [80.0, 0.0, 0.0], duration_s: 0.1}
