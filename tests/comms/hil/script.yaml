# The firmware's own script for the DDS demo: arm. Everything after (the walk, the e-stop) comes
# over Fast DDS from dds_drill.sh, which ends the run with a SIGTERM at 34 s; the shutdown at 45 s
# only bounds the run if that signal were lost (the check wants SIGTERM as the exit reason).
commands:
  - {t_s: 1.0, cmd: arm}
  - {t_s: 45.0, cmd: shutdown}
