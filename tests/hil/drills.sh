# The timeline of the HIL fault drills (sourced by hil_run.sh --drill; at_fw T waits until T s
# after the firmware's loop started, the clock of its script too). The firmware's script
# (drills_script.yaml) arms and re-arms; the scenario (scenarios/drills.yaml) releases the gantry
# at 10 s and silences l_knee at 28 s of the simulator's clock.
# Few processes on purpose: inside user-mode Linux creating one takes milliseconds of kernel time
# that nothing, the real-time loop included, can preempt.
stamp() { echo "${EPOCHREALTIME} $*"; }

# Every injected frame in one canplayer run, on the log's own clock: one frame of each kind of
# garbage while the robot stands (counted, ignored, no fault), then 1.5 s later a burst of
# impossible replies with drive 3's id (l_hip_pitch): more than the supervisor's
# implausible_replies_max within its window: a fault.
garbage="$(mktemp /dev/shm/garbage.XXXXXX)"
{
  echo "(0.000000) vcan0 000#01C000"            # drive 1 (l_hip_yaw) but 3 bytes: malformed
  echo "(0.010000) vcan0 123#DEADBEEF"          # an id nobody on the bus uses
  echo "(0.020000) vcan0 000#6380007FF8004100"  # a well-formed reply from drive 99: nobody
  echo "(0.030000) vcan0 000#01C0007FF8004100"  # drive 1 at 6.25 rad: a jump no drive can make
  for ((k = 0; k < 8; k++)); do
    printf '(1.5%02d000) vcan0 000#03C0007FF8004100\n' $((k * 5))
  done
} >"$garbage"
at_fw 4.5
stamp "garbage: singles, then the burst 1.5 s later"
canplayer -I "$garbage"
stamp "garbage: done"
rm -f "$garbage"

# The right leg's bus goes down and comes back while the re-armed robot stands (active from
# about 13 s); the script re-arms at 16.5 s.
at_fw 14.0
stamp "vcan1 down"
ip link set vcan1 down
at_fw 14.5
stamp "vcan1 up"
ip link set vcan1 up

# The operator's Ctrl-C: damping until the joints are still, exit motor mode on every drive, exit 0.
at_fw 34.5
stamp "SIGINT to the firmware (pid $FW_PID)"
kill -INT "$FW_PID"
