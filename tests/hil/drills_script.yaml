# The firmware's side of the HIL drills (tests/hil/drills.sh, scenarios/drills.yaml). No
# shutdown: the drills end with a SIGINT, as an operator's Ctrl-C would.
commands:
  - {t_s: 1.0, cmd: arm}
  - {t_s: 11.0, cmd: arm}    # after the garbage burst's fault
  - {t_s: 16.5, cmd: arm}    # after vcan1 went down (14.0) and came back (14.5)
  - {t_s: 31.0, cmd: arm}    # l_knee silent since 28 s of the simulator's clock: refused, naming it
