# The DDS demo's timeline (sourced by tests/hil/hil_run.sh --drill; at_fw T waits until T s after
# the firmware's loop started, after T0 S until S s after T0). The firmware's script (script.yaml) arms at 1 s and the firmware
# releases the gantry once it stands. Over Fast DDS: a six-step footstep plan at 16 s, an e-stop
# once that walk is over (26 s, or 10 s after the plan's verdict came), and a SIGTERM as
# `systemctl stop stride` sends 8 s after the e-stop's verdict (34 s at the earliest): damping
# until still, exit motor mode, exit 0. The simulator streams its localization estimates all
# along (stride-sim --dds). Each step waits for the one before: inside user-mode Linux a
# stride-cmd has been measured to take 6-40 s from its start to the robot's verdict.
stamp() { echo "$(date +%s.%N) $*"; }
here_comms="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here_comms/record_drill.sh"
stamp "recorder pid $record_pid"
cmd=("$bin/stride-cmd" --config "$config" --timeout 30)

at_fw 16.0
stamp "footsteps over DDS"
"${cmd[@]}" footsteps "$here_comms/plan.yaml"
stamp "footsteps: status $?"
done_t="$EPOCHREALTIME"

at_fw 26.0
after "$done_t" 10
stamp "estop over DDS"
"${cmd[@]}" estop
stamp "estop: status $?"
done_t="$EPOCHREALTIME"

at_fw 34.0
after "$done_t" 8
stamp "SIGTERM to the firmware (pid $FW_PID)"
kill -TERM "$FW_PID"
tail --pid="$FW_PID" -f /dev/null
stamp "the firmware exited"
# The recorder would wait for the simulator's localization stream to end too: it stops 3 s
# after the firmware (what the firmware wrote before it went is in by then, or acknowledged).
sleep 3
kill -INT "$record_pid"

wait "$record_pid"
stamp "recorder: status $?"
