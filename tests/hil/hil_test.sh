#!/bin/bash
# A HIL test as ctest runs it, inside toolchain/vcan-run (vcan0, vcan1 up): one run of
# hil_run.sh, then hil_check.py judges it from the simulator's and the firmware's reports and the
# candump log.
#   hil_test.sh walk|drills BIN_DIR OUT_DIR
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
mode="$1" bin="$2" out="$3"
config="$root/firmware/robots/stride_biped/robot_hil.yaml"
case "$mode" in
  walk)
    # The walking controller, six steps from the gantry (firmware/scripts/walk_six_steps.yaml).
    bash "$here/hil_run.sh" --bin "$bin" --out "$out" --config "$config" \
      --scenario "$here/scenarios/walk.yaml" --script "$root/firmware/scripts/walk_six_steps.yaml" \
      --controller walking
    run=$?
    /usr/bin/python3 "$here/hil_check.py" walk "$out" --config "$config" --steps 6 --json "$out/numbers.json"
    ;;
  drills)
    bash "$here/hil_run.sh" --bin "$bin" --out "$out" --config "$config" \
      --scenario "$here/scenarios/drills.yaml" --script "$here/drills_script.yaml" \
      --drill "$here/drills.sh"
    run=$?
    /usr/bin/python3 "$here/hil_check.py" drills "$out" --config "$config" --json "$out/numbers.json"
    ;;
  *) echo "hil_test: mode must be walk or drills" >&2; exit 2 ;;
esac
check=$?
[[ $run -ne 0 ]] && echo "hil_test: the run failed (status $run)"
[[ $run -eq 0 && $check -eq 0 ]]
