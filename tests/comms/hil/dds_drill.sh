# The DDS demo's timeline (sourced by tests/hil/hil_run.sh --drill; at_fw T waits until T s after
# the firmware started). The firmware's script (script.yaml) arms at 1 s; the scenario releases
# the gantry at 10 s. Over Fast DDS: a six-step footstep plan at 16 s, an e-stop at 26 s; the
# simulator streams its localization estimates all along (stride-sim --dds). At 34 s a SIGTERM,
# as `systemctl stop stride` sends: damping until still, exit motor mode, exit 0.
stamp() { echo "$(date +%s.%N) $*"; }
here_comms="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here_comms/record_drill.sh"
stamp "recorder pid $record_pid"
cmd=("$bin/stride-cmd" --config "$config" --timeout 30)

at_fw 16.0
stamp "footsteps over DDS"
"${cmd[@]}" footsteps "$here_comms/plan.yaml"
stamp "footsteps: status $?"

at_fw 26.0
stamp "estop over DDS"
"${cmd[@]}" estop
stamp "estop: status $?"

at_fw 34.0
stamp "SIGTERM to the firmware (pid $FW_PID)"
kill -TERM "$FW_PID"

wait "$record_pid"
stamp "recorder: status $?"
