# A velocity stream as a joystick would send it (renewed every 0.1 s), then nothing: the command
# watchdog (supervisor.command_timeout_s) makes the robot finish its step and stand.
commands:
  - {t_s: 1.0, cmd: arm}
  - {t_s: 9.0, cmd: walk_velocity, args: {vx_mps: 0.1, vy_mps: 0.0, wz_radps: 0.0}, repeat_s: 0.1, until_s: 12.0}
  - {t_s: 18.0, cmd: shutdown}
