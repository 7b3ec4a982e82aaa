# COMAN's fixed frequency swaying waist experiment (paper 002 Sec. V, Table I; swaying_test.cpp):
# a standing start; the test steps the left foot out to put the sole centres l_max (0.33 m, the
# stepping strategy's scaled l_max) apart at 2.0 s, then from 5.0 s commands three cycles of a
# lateral CoM sway at 1.05 Hz (WalkingController::command_sway) and judges the run by the
# simulator's ground truth: a fall, or a foot that tips.
duration_s: 10.0
seed: 17
start: standing
