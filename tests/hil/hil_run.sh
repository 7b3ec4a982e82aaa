#!/bin/bash
# One hardware-in-the-loop run on virtual CAN: the simulated robot (`stride-sim vcan`) and the
# firmware (`stride --script`) as separate processes on the same interfaces, with candump recording
# every frame. Run it where vcan0..N-1 exist (inside toolchain/vcan-run):
#
#   hil_run.sh --bin DIR --out DIR --scenario FILE --config FILE --script FILE
#              [--controller NAME] [--buses vcan0,vcan1] [--drill FILE] [--settle S]
#
# Leaves in --out: candump.log (candump -L, every bus), sim.json + ground_truth.csv (the
# simulator's report and time series), firmware.json (the firmware's report), blackbox/ (its
# black-box CSVs), sim.log, firmware.log, drill.log. A --drill file is sourced in the background
# once the firmware runs, with FW_T0 (its start, seconds since the epoch) and at_fw T (sleep until
# FW_T0 + T) defined. Exit status: the firmware's (0 = clean shutdown), 3 if the simulator never
# came up, 4 if the firmware had to be killed.
set -uo pipefail

bin="" out="" scenario="" config="" script="" controller="posture_hold" buses="vcan0,vcan1"
drill="" settle=2
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin) bin="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --scenario) scenario="$2"; shift 2 ;;
    --config) config="$2"; shift 2 ;;
    --script) script="$2"; shift 2 ;;
    --controller) controller="$2"; shift 2 ;;
    --buses) buses="$2"; shift 2 ;;
    --drill) drill="$2"; shift 2 ;;
    --settle) settle="$2"; shift 2 ;;
    *) echo "hil_run: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
for v in bin out scenario config script; do
  if [[ -z "${!v}" ]]; then echo "hil_run: --$v is required" >&2; exit 2; fi
done
rm -rf "$out"
mkdir -p "$out/blackbox"
ifaces=(${buses//,/ })

pids=()
cleanup() { for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done; }
trap cleanup EXIT

# 1. Every frame on every bus, kernel-stamped. Socket receive buffers may grow to 8 MB (the kernel
# caps SO_RCVBUF at rmem_max): while user-mode Linux's one CPU is busy with the firmware and the
# simulator, frames wait in candump's socket instead of being lost; -d reports any drop.
sysctl -q -w net.core.rmem_max=8388608 2>/dev/null || true
if [[ -n "${HIL_NO_CANDUMP:-}" ]]; then sleep 1000 & else candump -L -d -r 8388608 "${ifaces[@]}" >"$out/candump.log" 2>"$out/candump.err" & fi
candump_pid=$!
pids+=("$candump_pid")

# 2. The simulated robot, hanging in the gantry with its drives off.
"$bin/stride-sim" vcan --scenario "$scenario" --report "$out/sim.json" \
  --csv "$out/ground_truth.csv" --buses "$buses" >"$out/sim.log" 2>&1 &
sim_pid=$!
pids+=("$sim_pid")
# Up once its IMU talks (id 0x040).
for ((i = 0; i < 400; i++)); do
  grep -q " 040#" "$out/candump.log" 2>/dev/null && break
  [[ -n "${HIL_NO_CANDUMP:-}" ]] && { sleep 2; echo " 040#" >>"$out/candump.log"; break; }
  if ! kill -0 "$sim_pid" 2>/dev/null; then break; fi
  sleep 0.05
done
if ! grep -q " 040#" "$out/candump.log"; then
  echo "hil_run: stride-sim did not come up:" >&2
  cat "$out/sim.log" >&2
  exit 3
fi

# 3. The firmware.
"$bin/stride" --config "$config" --script "$script" --controller "$controller" \
  --report "$out/firmware.json" --black-box "$out/blackbox" --status-period 5 \
  >"$out/firmware.log" 2>&1 &
fw_pid=$!
pids+=("$fw_pid")
FW_T0="$(date +%s.%N)"
export FW_T0
echo "hil_run: simulator pid $sim_pid, firmware pid $fw_pid (controller $controller), buses $buses"

# 4. The drill's actions, on their own timeline.
drill_pid=""
if [[ -n "$drill" ]]; then
  (
    at_fw() {
      local now
      now="$(date +%s.%N)"
      local d
      d="$(awk -v a="$FW_T0" -v t="$1" -v n="$now" 'BEGIN { d = a + t - n; print (d > 0 ? d : 0) }')"
      sleep "$d"
    }
    # shellcheck source=/dev/null
    source "$drill"
  ) >"$out/drill.log" 2>&1 &
  drill_pid=$!
  pids+=("$drill_pid")
fi

# 5. Wait for the firmware to shut down by itself (its script ends with `shutdown`); kill it if it
# hangs far beyond the script.
fw_status=""
for ((i = 0; i < 1800; i++)); do
  if ! kill -0 "$fw_pid" 2>/dev/null; then
    wait "$fw_pid"
    fw_status=$?
    break
  fi
  sleep 0.1
done
if [[ -z "$fw_status" ]]; then
  echo "hil_run: the firmware did not exit; SIGTERM" >&2
  kill -TERM "$fw_pid" 2>/dev/null
  sleep 10
  kill -KILL "$fw_pid" 2>/dev/null
  wait "$fw_pid" 2>/dev/null
  fw_status=4
fi
[[ -n "$drill_pid" ]] && wait "$drill_pid" 2>/dev/null

# 6. The simulator a little longer (what happens after the drives left motor mode), then its report.
sleep "$settle"
kill -TERM "$sim_pid" 2>/dev/null
wait "$sim_pid"
sim_status=$?
kill -INT "$candump_pid" 2>/dev/null
wait "$candump_pid" 2>/dev/null
trap - EXIT
echo "hil_run: firmware exit $fw_status, simulator exit $sim_status, $(wc -l <"$out/candump.log") frames logged"
tail -n 25 "$out/firmware.log"
tail -n 2 "$out/sim.log"
if [[ "$sim_status" -ne 0 && "$fw_status" -eq 0 ]]; then exit 5; fi
exit "$fw_status"
