#!/bin/bash
# The vcan demo commanded over Fast DDS, as ctest runs it inside toolchain/vcan-run (vcan0, vcan1
# up): tests/hil/hil_run.sh with the walking controller, a firmware script that only arms and shuts
# down, the simulator publishing its localization over DDS (stride-sim --dds) and dds_drill.sh
# sending a footstep plan and an e-stop with stride-cmd while stride-record records; then
# dds_hil_check.py judges it and stride-plot draws it.
#   dds_hil_test.sh BIN_DIR OUT_DIR
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
bin="$1" out="$2"
config="$root/firmware/robots/stride_biped/robot_hil.yaml"
# A domain of its own (the firmware, the simulator and the tools all read it).
export STRIDE_DDS_DOMAIN=$((100 + $$ % 100))
bash "$root/tests/hil/hil_run.sh" --bin "$bin" --out "$out" --config "$config" \
  --scenario "$here/scenario.yaml" --script "$here/script.yaml" --controller walking \
  --drill "$here/dds_drill.sh" --sim-arg --dds
run=$?
echo "== drill"
cat "$out/drill.log"
echo "== recorder"
grep -v "^\s*$" "$out/record.log" | tail -n 25
/usr/bin/python3 "$here/dds_hil_check.py" "$out" "$config"
check=$?
"$bin/stride-plot" "$out/recording" --ground-truth "$out/ground_truth.csv" \
  --out "$out/walk.png" --title "stride: a walk and an e-stop commanded over Fast DDS (vcan)"
plot=$?
[[ $run -ne 0 ]] && echo "dds_hil_test: the run failed (status $run)"
[[ $run -eq 0 && $check -eq 0 && $plot -eq 0 ]]
