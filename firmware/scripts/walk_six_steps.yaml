# From the gantry: arm (probe, motor mode drive by drive, 2 s ramp to the standing posture), wait
# for the rig to release the robot (the HIL scenario releases it at 10 s of its own time, which
# runs a few seconds ahead of the firmware's), walk six steps of 0.1 m (world frame: the robot starts at the origin facing +x, feet at y = +-0.10 m), stand, shut down.
#   stride --config ../robots/stride_biped/robot_hil.yaml --controller walking --script walk_six_steps.yaml
commands:
  - {t_s: 1.0, cmd: arm}
  - t_s: 12.0
    cmd: footsteps
    args:
      step_duration_s: 0.8
      double_support_s: 0.2
      steps:
        - {side: left, x_m: 0.10, y_m: 0.10, yaw_rad: 0.0}
        - {side: right, x_m: 0.20, y_m: -0.10, yaw_rad: 0.0}
        - {side: left, x_m: 0.30, y_m: 0.10, yaw_rad: 0.0}
        - {side: right, x_m: 0.40, y_m: -0.10, yaw_rad: 0.0}
        - {side: left, x_m: 0.50, y_m: 0.10, yaw_rad: 0.0}
        - {side: right, x_m: 0.50, y_m: -0.10, yaw_rad: 0.0}
  - {t_s: 20.0, cmd: stand}
  - {t_s: 22.0, cmd: shutdown}
