# The timeline of the HIL fault drills (sourced by hil_run.sh --drill; at_fw T waits until T s
# after the firmware started). The firmware's script (drills_script.yaml) arms and re-arms; the
# scenario (scenarios/drills.yaml) releases the gantry at 5 s and silences l_knee at 21 s.
stamp() { echo "$(date +%s.%N) $*"; }

# Garbage, one frame of each kind, while the robot stands: counted, ignored, no fault.
at_fw 7.0
stamp "garbage: singles"
cansend vcan0 000#01C000              # drive 1 (l_hip_yaw) but 3 bytes: malformed
cansend vcan0 123#DEADBEEF            # an id nobody on the bus uses
cansend vcan0 000#6380007FF8004100    # a well-formed reply from drive 99: nobody
cansend vcan0 000#01C0007FF8004100    # drive 1 at 6.25 rad: a jump no drive can make
# A burst of impossible replies with drive 3's id (l_hip_pitch): more than the supervisor's
# implausible_replies_max within its window: a fault.
at_fw 8.5
stamp "garbage: burst"
cangen vcan0 -I 000 -L 8 -D 03C0007FF8004100 -n 8 -g 5

# The right leg's bus goes down and comes back; the script re-arms at 16.5 s.
at_fw 15.0
stamp "vcan1 down"
ip link set vcan1 down
at_fw 15.5
stamp "vcan1 up"
ip link set vcan1 up
