#!/bin/bash
# One hardware-in-the-loop run on virtual CAN: the simulated robot (`stride-sim vcan`) and the
# firmware (`stride --script`) as separate processes on the same interfaces, every frame recorded.
# Run it where vcan0..N-1 exist (inside toolchain/vcan-run):
#
#   hil_run.sh --bin DIR --out DIR --scenario FILE --config FILE --script FILE
#              [--controller NAME] [--buses vcan0,vcan1] [--drill FILE] [--settle S]
#              [--recorder stride-canlog|candump] [--sim-arg ARG]...
#
# Leaves in --out: candump.log (every bus in candump's -L format; by default written by
# stride-canlog, which batches its reads: inside user-mode Linux, at ~60 us per system call,
# candump's one call per frame kept 45-80 % of a walk's frames; --recorder candump records with
# can-utils' own candump -L -d, dropped frames reported in it), sim.json + ground_truth.csv (the
# simulator's report and time series), firmware.json (the firmware's report), blackbox/ (its
# black-box CSVs), sim.log, firmware.log, drill.log. A --drill file is sourced in the background
# once the firmware's loop runs, with FW_T0 (the loop's start, seconds since the epoch; the origin
# of the firmware script's times too), FW_PID (its process), at_fw T (sleep until FW_T0 + T) and
# after T0 S (until S s after T0, an $EPOCHREALTIME value) defined. Exit status: the firmware's
# (0 = clean shutdown), 3 if the simulator never came up, 4 if the firmware had to be killed.
set -uo pipefail

bin="" out="" scenario="" config="" script="" controller="posture_hold" buses="vcan0,vcan1"
drill="" settle=2 recorder="stride-canlog"
sim_args=()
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
    --recorder) recorder="$2"; shift 2 ;;
    --sim-arg) sim_args+=("$2"); shift 2 ;;  # one more argument for stride-sim (e.g. --dds)
    *) echo "hil_run: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
for v in bin out scenario config script; do
  if [[ -z "${!v}" ]]; then echo "hil_run: --$v is required" >&2; exit 2; fi
done
rm -rf "$out"
mkdir -p "$out"
final_out="$out"
# Everything the processes write goes to memory (/dev/shm, a tmpfs) during the run and is copied
# out at the end: inside user-mode Linux a write to the host's filesystem (hostfs) is carried out
# synchronously by the UML kernel, and stalls every process in it, the real-time loop included,
# for as long as the host takes (tens of ms on a busy host).
if work="$(mktemp -d /dev/shm/hil.XXXXXX 2>/dev/null)"; then
  out="$work"
fi
mkdir -p "$out/blackbox"
ifaces=(${buses//,/ })
# The kernel's receive backlog: a frame it drops there (softnet_stat's second column) reaches no
# socket, and no socket counts it.
cat /proc/net/softnet_stat >"$out/softnet_start.txt" 2>/dev/null
# UDP's counters (Fast DDS's transport here): RcvbufErrors counts datagrams a full socket dropped.
cat /proc/net/snmp >"$out/snmp_start.txt" 2>/dev/null
# And how busy the guest's one CPU was (/proc/stat's first line, at both ends: idle is column 4).
head -n 1 /proc/stat >"$out/cpu_start.txt" 2>/dev/null

pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done
  if [[ "$out" != "$final_out" ]]; then cp -r "$out"/. "$final_out"/ 2>/dev/null; rm -rf "$out"; fi
}
trap cleanup EXIT

# 1. Every frame on every bus, kernel-stamped. Socket receive buffers may grow to 8 MB (the kernel
# caps SO_RCVBUF at rmem_max): while user-mode Linux's one CPU is busy with the firmware and the
# simulator, frames wait in the recorder's socket instead of being lost (both report drops).
sysctl -q -w net.core.rmem_max=8388608 2>/dev/null || true
# And Fast DDS's UDP sockets (robot_hil.yaml's dds.socket_buffer_bytes) may send from as much.
sysctl -q -w net.core.wmem_max=8388608 2>/dev/null || true
# candump exits when an interface goes down (a drill takes vcan1 down and up): one candump per
# interface, started again whenever it ends, each appending to its own log; merged at the end
# (the checks sort by kernel stamp).
capture_pids=()
# The capture shares user-mode Linux's one CPU with the robot. candump reads one frame per system
# call; at SCHED_FIFO 70 it kept up with the DDS demo's buses but woke for every frame, and the
# firmware missed 40+ deadlines per run. It is an observer: it runs below everything it watches,
# at nice 10 (its 8 MB socket buffers hold what it has not read yet), so that the firmware's own
# non-real-time threads (Fast DDS, the command listener) get the CPU first (STRIDE_CAPTURE_RT=PRIO
# for SCHED_FIFO, STRIDE_CAPTURE_NICE=N for another CFS weight, where the host can afford them).
cap_rt=()
if ((${STRIDE_CAPTURE_RT:-0} > 0)) && chrt -f "$STRIDE_CAPTURE_RT" true 2>/dev/null; then
  cap_rt=(chrt -f "$STRIDE_CAPTURE_RT")
elif nice -n "${STRIDE_CAPTURE_NICE:-10}" true 2>/dev/null; then
  cap_rt=(nice -n "${STRIDE_CAPTURE_NICE:-10}")
fi
if [[ "$recorder" == candump ]]; then
  for i in "${ifaces[@]}"; do
    (
      # On TERM: stop candump and wait for it, so that its last buffered lines are in the log
      # before the logs are merged. Every restart is written down (a gap in the capture).
      trap 'kill -TERM $cpid 2>/dev/null; wait $cpid; exit 0' TERM
      while :; do
        "${cap_rt[@]}" candump -L -d -r 8388608 "$i" >>"$out/candump_$i.log" 2>>"$out/candump.err" &
        cpid=$!
        wait "$cpid"
        echo "hil_run: candump on $i ended (status $?) at $EPOCHREALTIME; restarting" \
          >>"$out/candump.err"
        sleep 0.1
      done
    ) &
    capture_pids+=($!)
  done
else
  "${cap_rt[@]}" "$bin/stride-canlog" "${ifaces[@]}" >"$out/candump.log" 2>"$out/candump.err" &
  capture_pids+=($!)
fi
pids+=("${capture_pids[@]}")

# The guest's own latency, at the top priority inside it: when this monitor wakes late, nothing in
# the guest could run (the host held user-mode Linux's CPU, or the guest kernel was busy), and a
# deadline the firmware missed then says nothing about the firmware (hil_check.py lays the two
# side by side). Every 2 ms: at ~60 us per system call here, a few % of the guest's CPU.
# A second one just above the firmware and the simulator (SCHED_FIFO 80) and below ksoftirqd
# (90, toolchain/vcan-run): it is late when the network softirq or the kernel held the CPU, which
# the top one does not see, and never because of the firmware or the simulator themselves.
guestmon_pids=()
if [[ -x "$bin/stride-hostmon" ]]; then
  "$bin/stride-hostmon" --prio 99 --period-us 2000 --stall-ms 1 --out "$out/guestmon.json" \
    2>"$out/guestmon.err" &
  guestmon_pids+=($!)
  "$bin/stride-hostmon" --prio "${STRIDE_GUESTMON_ABOVE_FW:-85}" --period-us 2000 --stall-ms 1 \
    --out "$out/guestmon_above_fw.json" 2>"$out/guestmon_above_fw.err" &
  guestmon_pids+=($!)
  pids+=("${guestmon_pids[@]}")
fi

# 2. The simulated robot, hanging in the gantry with its drives off. At the firmware's real-time
# priority (robot_hil.yaml: SCHED_FIFO 80): the drives and sensors are hardware on the robot, they
# do not wait for the firmware to leave them CPU time; below it, the firmware starved the simulator
# on user-mode Linux's one CPU (drives "silent" for 20+ ms). Equal priorities never preempt each
# other, and both sleep most of every period. Where chrt is refused, it runs without.
sim_rt=(chrt -f 80)
chrt -f 80 true 2>/dev/null || sim_rt=()
"${sim_rt[@]}" "$bin/stride-sim" vcan --scenario "$scenario" --report "$out/sim.json" \
  --csv "$out/ground_truth.csv" --buses "$buses" "${sim_args[@]}" >"$out/sim.log" 2>&1 &
sim_pid=$!
pids+=("$sim_pid")
# Up once its IMU talks (id 0x040 on the first bus).
if ! timeout 20 candump -n 1 "${ifaces[0]},040:7FF" >/dev/null 2>&1; then
  echo "hil_run: stride-sim did not come up:" >&2
  cat "$out/sim.log" >&2
  exit 3
fi

# A third guest monitor, outside real time (SCHED_OTHER, nice 0), from here on (the simulator's
# start-up at its real-time priority, loading the model, held it 1.3 s): how long the processes
# that are not real time (Fast DDS's tools and the firmware's own DDS threads, the capture at
# nice 10 still longer) waited for the CPU. Every 10 ms: they need not be timely, only not starved.
if [[ -x "$bin/stride-hostmon" ]]; then
  "$bin/stride-hostmon" --prio 0 --period-us 10000 --stall-ms 50 \
    --out "$out/guestmon_normal.json" 2>"$out/guestmon_normal.err" &
  guestmon_pids+=($!)
  pids+=($!)
fi

# 3. The firmware. FW_PID is `timeout`'s, which passes a signal on to the firmware and gives it
# 90 s more before a KILL, as systemd's default TimeoutStopSec. A drill's SIGTERM reaches the
# firmware through it; with 10 s, it killed a firmware that was still waiting (for at most 2 s a
# topic, then) for a starved recorder to acknowledge its last telemetry.
timeout -k 90 240 "$bin/stride" --config "$config" --script "$script" --controller "$controller" --buses "$buses" \
  --report "$out/firmware.json" --black-box "$out/blackbox" --status-period 5 \
  >"$out/firmware.log" 2>&1 &
fw_pid=$!
pids+=("$fw_pid")
# A drill's clock starts with the firmware's loop (its log's "running at"), the origin of its
# script's times. Timed from the process start instead, a drill hit another phase of the script
# whenever the start-up (Fast DDS, the config, locking memory) took longer: 2.6-2.7 s inside
# user-mode Linux in three CI runs, 5.1 s in a fourth, where the bus went down while the robot was
# still in the previous drill's fault instead of standing, and no bus fault came. (-F: the log
# may not exist yet when tail starts.)
if [[ -n "$drill" ]]; then
  grep -q -m 1 "running at" < <(timeout 60 tail -n +1 -F "$out/firmware.log" 2>/dev/null)
fi
FW_T0="$EPOCHREALTIME"
FW_PID="$fw_pid"
export FW_T0 FW_PID
echo "hil_run: simulator pid $sim_pid, firmware pid $fw_pid (controller $controller), buses $buses"

# 4. The drill's actions, on their own timeline.
drill_pid=""
if [[ -n "$drill" ]]; then
  (
    # Microsecond arithmetic in bash itself: no date/awk processes and no subshells (each costs
    # milliseconds of kernel time inside user-mode Linux), one sleep per wait.
    # after T0 S: sleep until S s (a non-negative decimal) after T0, an $EPOCHREALTIME value.
    after() {
      local int=${2%.*} frac=0 us
      [[ "$2" == *.* ]] && frac=${2#*.}
      frac="${frac}000000"
      local d=$((${1/./} + int * 1000000 + 10#${frac:0:6} - ${EPOCHREALTIME/./}))
      if ((d > 0)); then
        printf -v us '%06d' $((d % 1000000))
        sleep "$((d / 1000000)).$us"
      fi
    }
    at_fw() { after "$FW_T0" "$1"; }
    # shellcheck source=/dev/null
    source "$drill"
  ) >"$out/drill.log" 2>&1 &
  drill_pid=$!
  pids+=("$drill_pid")
fi

# 5. Wait for the firmware to shut down by itself (its script ends with `shutdown`; `timeout`
# stops it if it hangs far beyond that). A blocking wait, not a polling loop: every `sleep` would
# be a new process, and process creation stalls user-mode Linux.
wait "$fw_pid"
fw_status=$?
if [[ $fw_status -eq 124 || $fw_status -eq 137 ]]; then
  echo "hil_run: the firmware did not exit; it was stopped" >&2
  fw_status=4
fi
[[ -n "$drill_pid" ]] && wait "$drill_pid" 2>/dev/null
head -n 1 /proc/stat >"$out/cpu_end.txt" 2>/dev/null  # the firmware's run, not the wait after it
for p in "${guestmon_pids[@]}"; do
  kill -TERM "$p" 2>/dev/null
  wait "$p" 2>/dev/null
done

# 6. The simulator a little longer (what happens after the drives left motor mode), then its report.
sleep "$settle"
kill -TERM "$sim_pid" 2>/dev/null
wait "$sim_pid"
sim_status=$?
# The buses are quiet now: let the recorders drain their socket queues (the log files stop
# growing) before they are stopped; a capture that fell behind would otherwise lose its tail.
if [[ "$recorder" == candump ]]; then
  prev="" sizes=""
  for _ in $(seq 1 40); do
    sizes=$(stat -c %s "$out"/candump_*.log 2>/dev/null | tr '\n' ' ')
    [[ "$sizes" == "$prev" ]] && break
    prev="$sizes"
    sleep 0.25
  done
fi
cat /proc/net/softnet_stat >"$out/softnet_end.txt" 2>/dev/null
cat /proc/net/snmp >"$out/snmp_end.txt" 2>/dev/null
dmesg >"$out/dmesg.txt" 2>/dev/null  # what the guest's kernel said (the OOM killer, say)
for p in "${capture_pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
for p in "${capture_pids[@]}"; do wait "$p" 2>/dev/null; done
if [[ "$recorder" == candump ]]; then
  for i in "${ifaces[@]}"; do cat "$out/candump_$i.log" 2>/dev/null; done >"$out/candump.log"
  rm -f "$out"/candump_*.log
fi
trap - EXIT
if [[ "$out" != "$final_out" ]]; then
  cp -r "$out"/. "$final_out"/
  rm -rf "$out"
  out="$final_out"
fi
echo "hil_run: firmware exit $fw_status, simulator exit $sim_status, $(wc -l <"$out/candump.log") frames logged"
# user nice system idle iowait irq softirq steal: busy = all but idle and iowait.
if read -r _ u0 n0 s0 i0 w0 q0 sq0 _ <"$out/cpu_start.txt" && read -r _ u1 n1 s1 i1 w1 q1 sq1 _ <"$out/cpu_end.txt"; then
  busy=$(((u1 - u0) + (n1 - n0) + (s1 - s0) + (q1 - q0) + (sq1 - sq0)))
  idle=$(((i1 - i0) + (w1 - w0)))
  if ((busy + idle > 0)); then
    echo "hil_run: the guest's CPU was $((100 * busy / (busy + idle))) % busy"
  fi
fi 2>/dev/null
if [[ -s "$out/guestmon_normal.json" ]]; then
  /usr/bin/python3 - "$out/guestmon_normal.json" <<'PY' 2>/dev/null
import json, sys
report = json.load(open(sys.argv[1]))
cpus = report["cpus"]
worst = max(c["max_us"] for c in cpus) / 1000.0
late = [w["late_ms"] for c in cpus for w in c.get("late", [])]
share = 100.0 * sum(late) / 1000.0 / max(report["duration_s"], 1e-3)
print(f"hil_run: processes outside real time waited up to {worst:.0f} ms for the CPU "
      f"({sum(1 for x in late if x >= 500)} waits >= 500 ms, {sum(late) / 1000:.1f} s in "
      f"waits >= 50 ms, {share:.1f} % of the run)")
PY
fi
tail -n 25 "$out/firmware.log"
tail -n 2 "$out/sim.log"
if [[ "$sim_status" -ne 0 && "$fw_status" -eq 0 ]]; then exit 5; fi
exit "$fw_status"
