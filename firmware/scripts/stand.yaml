# Arm, stand for 20 s, shut down: the posture-hold bring-up on any rig.
#   stride --config ../robots/stride_biped/robot.yaml --script stand.yaml
# Format: firmware/include/stride/firmware/script.hpp. Times in seconds after the loop started.
commands:
  - {t_s: 1.0, cmd: arm}
  - {t_s: 21.0, cmd: shutdown}
