# stride_biped for hardware-in-the-loop on virtual CAN inside user-mode Linux (toolchain/vcan-run,
# tests/hil, toolchain/demo): the robot of robot.yaml on two buses, one per leg, at 250 Hz. Same
# schema as robot.yaml (see its header); only the rate, the bus layout, the cycle-counted
# thresholds and the real-time CPU differ.
#
# Why 250 Hz and two buses: user-mode Linux has one CPU, shared by the firmware, the simulator and
# candump, and every socket call costs ~35-75 us there (ARCHITECTURE.md). Two interfaces halve the
# firmware's and the simulator's system calls per cycle against four, and 250 Hz leaves each cycle
# 4 ms, about ten times what a cycle of either process costs there; the same binaries run robot.yaml (500 Hz, 4 buses) where the host kernel has vcan.
# Bus budget at 250 Hz (worst-case frames, 135 bits for 8 data bytes; 70 % = 2800 bits/cycle):
#   left  6 joints + IMU + l_foot  (12 + 3 + 2) x 135 x 250 = 573 750 bit/s = 57.4 %
#   right 6 joints + r_foot        (12 + 2)     x 135 x 250 = 472 500 bit/s = 47.3 %
# (500 Hz on these two buses would be 115 % and 95 %: refused by the loader.)

robot: stride_biped
urdf: robot.urdf
loop_rate_hz: 250
bus_load_budget: 0.70

buses:
  - {name: left, interface: vcan0, bitrate_bps: 1000000, host_id: 0x000}
  - {name: right, interface: vcan1, bitrate_bps: 1000000, host_id: 0x000}

imu: {bus: left, base_id: 0x040}

# The rig's hoist (hal/PROTOCOLS.md, "Rig devices"): released by the supervisor at the end of
# arming. A robot without one leaves this out; the operator lowers it by hand.
gantry: {bus: left, id: 0x060}

ft_sensors:
  - {name: l_foot, bus: left, base_id: 0x050}
  - {name: r_foot, bus: right, base_id: 0x052}

plausibility:
  position_margin_rad: 0.2
  jump_slack_rad: 0.05

joints:
  - name: l_hip_yaw
    bus: left
    drive_id: 1
    direction: 1
    zero_offset_rad: 0.0
    ranges: &ak70_10  # CubeMars AK70-10 MIT-mode ranges (drive firmware constants)
      p_min_rad: -12.5
      p_max_rad: 12.5
      v_min_radps: -50.0
      v_max_radps: 50.0
      kp_min: 0.0
      kp_max: 500.0
      kd_min: 0.0
      kd_max: 5.0
      tau_min_Nm: -25.0
      tau_max_Nm: 25.0
    limits: {position_min_rad: -0.5, position_max_rad: 0.8, velocity_max_radps: 40.0, effort_max_Nm: 24.8}
    gains: {kp: 40.0, kd: 1.0}
  - name: l_hip_roll
    bus: left
    drive_id: 2
    direction: 1
    zero_offset_rad: 0.0
    ranges: &ak80_64  # CubeMars AK80-64 MIT-mode ranges
      p_min_rad: -12.5
      p_max_rad: 12.5
      v_min_radps: -8.0
      v_max_radps: 8.0
      kp_min: 0.0
      kp_max: 500.0
      kd_min: 0.0
      kd_max: 5.0
      tau_min_Nm: -144.0
      tau_max_Nm: 144.0
    limits: {position_min_rad: -0.4, position_max_rad: 0.8, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 200.0, kd: 4.0}
  - name: l_hip_pitch
    bus: left
    drive_id: 3
    direction: 1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: -1.8, position_max_rad: 0.6, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 200.0, kd: 4.0}
  - name: l_knee
    bus: left
    drive_id: 4
    direction: 1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: 0.0, position_max_rad: 2.2, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 200.0, kd: 4.0}
  - name: l_ankle_pitch
    bus: left
    drive_id: 5
    direction: 1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: -1.0, position_max_rad: 0.8, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 150.0, kd: 3.0}
  - name: l_ankle_roll
    bus: left
    drive_id: 6
    direction: 1
    zero_offset_rad: 0.0
    ranges: *ak70_10
    limits: {position_min_rad: -0.5, position_max_rad: 0.5, velocity_max_radps: 40.0, effort_max_Nm: 24.8}
    gains: {kp: 40.0, kd: 1.0}
  - name: r_hip_yaw
    bus: right
    drive_id: 7
    direction: 1
    zero_offset_rad: 0.0
    ranges: *ak70_10
    limits: {position_min_rad: -0.8, position_max_rad: 0.5, velocity_max_radps: 40.0, effort_max_Nm: 24.8}
    gains: {kp: 40.0, kd: 1.0}
  - name: r_hip_roll
    bus: right
    drive_id: 8
    direction: 1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: -0.8, position_max_rad: 0.4, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 200.0, kd: 4.0}
  - name: r_hip_pitch
    bus: right
    drive_id: 9
    direction: -1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: -1.8, position_max_rad: 0.6, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 200.0, kd: 4.0}
  - name: r_knee
    bus: right
    drive_id: 10
    direction: -1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: 0.0, position_max_rad: 2.2, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 200.0, kd: 4.0}
  - name: r_ankle_pitch
    bus: right
    drive_id: 11
    direction: -1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: -1.0, position_max_rad: 0.8, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 150.0, kd: 3.0}
  - name: r_ankle_roll
    bus: right
    drive_id: 12
    direction: 1
    zero_offset_rad: 0.0
    ranges: *ak70_10
    limits: {position_min_rad: -0.5, position_max_rad: 0.5, velocity_max_radps: 40.0, effort_max_Nm: 24.8}
    gains: {kp: 40.0, kd: 1.0}

# Slightly crouched stance, feet under the hips: hip pitch -a, knee 2a, ankle pitch -a (equal
# thigh and shank lengths keep the foot flat and under the hip centre), a = 0.3 rad: 2 cm lower
# than straight legs, knees away from their singularity.
posture_hold:
  ramp_time_s: 2.0
  enter_motor_mode: true
  posture:
    l_hip_yaw: 0.0
    l_hip_roll: 0.0
    l_hip_pitch: -0.3
    l_knee: 0.6
    l_ankle_pitch: -0.3
    l_ankle_roll: 0.0
    r_hip_yaw: 0.0
    r_hip_roll: 0.0
    r_hip_pitch: -0.3
    r_knee: 0.6
    r_ankle_pitch: -0.3
    r_ankle_roll: 0.0

# Counted in cycles of 4 ms. Looser than robot.yaml's 10 ms on purpose, for the rig: inside
# user-mode Linux every process is a host process of its own, and on a busy host the simulator can
# be descheduled for 20-45 ms while the firmware runs on (measured: drive reply gaps p99.9 22 ms,
# max 45 ms in a 20 s run next to other builds). Simulated time stops with the simulator, so its
# drives never time out in such a stall; on the robot, robot.yaml's 5 cycles apply. A drive silent
# for more than 8 cycles (32 ms) faults; so do 10 consecutive deadline misses (40 ms). The rig's
# own stalls are the host's, not the firmware's: with UML under normal host scheduling, wake
# latency max 26-31 ms and 20-35 missed deadlines in a 20 s walk on an idle host; since
# toolchain/vcan-run runs UML under the host's SCHED_FIFO, 0-2 misses in 6300 cycles, wake latency
# max 1.8-7.6 ms, with builds running beside it. The margins stay for hosts that refuse SCHED_FIFO.
thresholds:
  joint_missed_reads_max: 8
  imu_missed_reads_max: 8
  ft_missed_reads_max: 10
  deadline_misses_consecutive_max: 10

# User-mode Linux has one CPU (0).
realtime:
  priority: 80
  cpu: 0

# The supervisor. Damping on a fault is kp = 0 with these kd, plus the weight support and the
# lowering path: the robot folds onto its feet instead of dropping (pelvis descent <= 1 m/s,
# checked in simulation by tests/supervisor). Every joint gets
# the drives' largest kd: it is all that slows a robot the support cannot carry.
supervisor:
  ramp_time_s: 2.0
  arm_probe_timeout_s: 0.2
  arm_position_margin_rad: 0.05
  position_limit_margin_rad: 0.1
  limit_violation_cycles: 2
  temperature_max_C: 80.0
  implausible_replies_max: 3
  implausible_window_s: 1.0
  tilt_max_rad: 0.8
  arm_tilt_max_rad: 0.3
  command_timeout_s: 0.5
  still_velocity_radps: 0.1
  still_time_s: 0.3
  shutdown_timeout_s: 5.0
  black_box_s: 5.0
  # Lowering (a fault, damp or shutdown on the ground): the weight is carried while the damping's
  # velocity reference folds the legs into this crouch, held, then let go. Hip pitch, knee and
  # ankle pitch end just inside their stops (-1.8, 2.2, -1.0 rad), torso leaning 0.6 rad forward,
  # the CoM ~9 cm ahead of the ankles and inside the feet, so gravity presses each joint into its
  # stop and the folded robot rests on its feet once the support has gone; the knees spread
  # (hip roll 0.15 rad) so that both legs do not sway sideways together.
  # tests/supervisor/open_ground_fault_test.cpp.
  lowered_posture: {l_hip_pitch: -1.78, l_knee: 2.18, l_ankle_pitch: -0.98, l_hip_roll: 0.15,
                    r_hip_pitch: -1.78, r_knee: 2.18, r_ankle_pitch: -0.98, r_hip_roll: -0.15}
  lower_time_s: 2.0
  lowering_tracking_per_s: 3.0
  support_hold_s: 0.5
  support_fade_s: 6.0
  damping_kd:
    l_hip_yaw: 5.0
    l_hip_roll: 5.0
    l_hip_pitch: 5.0
    l_knee: 5.0
    l_ankle_pitch: 5.0
    l_ankle_roll: 5.0
    r_hip_yaw: 5.0
    r_hip_roll: 5.0
    r_hip_pitch: 5.0
    r_knee: 5.0
    r_ankle_pitch: 5.0
    r_ankle_roll: 5.0

# Fast DDS (schema in robot.yaml). Inside user-mode Linux every message costs system calls (about
# 60 us each) on the one CPU the real-time loop shares with the simulator. Measured in the DDS demo
# (tests/comms/hil), one run each:
# - Socket buffers 4 MiB, not the kernel's 208 KiB: with those, readers off the CPU for a moment
#   overflowed, 13617 of 36177 datagrams dropped (/proc/net/snmp RcvbufErrors), every repair
#   waiting for a heartbeat. tests/hil/hil_run.sh raises net.core.rmem_max / wmem_max to 8 MiB.
# - Topics at 10 Hz: at 25-50 Hz stride-cmd's commands reached the firmware 6-20 s late.
# - Heartbeats every 1 s, not 0.1 s: at 10 Hz topics a 0.1 s heartbeat asks the readers for a
#   reply to nearly every sample; with it the guest was 96 % busy and a footstep plan took 43 s
#   from stride-cmd's start to a verdict (stale), with 1 s 81 % and 6 s.
# - History 10 s, not 2: a reliable recorder starved of the CPU lost single samples with 2 s (the
#   writer had dropped them before the repair request came); 10 s of these topics is < 2 MB.
# UDP on 127.0.0.1 only: the shared-memory transport stops delivering there under load. Commands
# may be a little older (a tool's start takes seconds in UML).
dds:
  shared_memory: false
  socket_buffer_bytes: 4194304
  heartbeat_period_s: 1.0
  history_s: 10.0
  rates_hz: {joint_states: 10, imu: 10, estimator: 10, controller: 10, cycle_timing: 10,
             supervisor: 10, comms_status: 1}
  commands: {max_age_s: 2.0}
