# The firmware's own script for the DDS demo: arm, and shut down at the end. Everything in
# between (the walk, the e-stop) comes over Fast DDS from dds_drill.sh.
commands:
  - {t_s: 1.0, cmd: arm}
  - {t_s: 36.0, cmd: shutdown}
