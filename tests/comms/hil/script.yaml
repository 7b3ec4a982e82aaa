# The firmware's own script for the DDS demo: arm. Everything after (the walk, the e-stop) comes
# over Fast DDS from dds_drill.sh, which ends the run with a SIGTERM (34 s at the earliest, later
# when stride-cmd is slow); the shutdown at 100 s only bounds the run if that signal were lost
# (the check wants SIGTERM as the exit reason).
commands:
  - {t_s: 1.0, cmd: arm}
  - {t_s: 100.0, cmd: shutdown}
