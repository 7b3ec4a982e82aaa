# Arm, stand, e-stop (damping at once), re-arm (clears the fault), damp, shut down.
commands:
  - {t_s: 1.0, cmd: arm}
  - {t_s: 5.0, cmd: estop}
  - {t_s: 8.0, cmd: arm}
  - {t_s: 12.0, cmd: damp}
  - {t_s: 14.0, cmd: shutdown}
