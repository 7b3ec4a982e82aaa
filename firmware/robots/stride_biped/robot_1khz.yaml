# stride_biped, 12 joints at 1 kHz within the 70 % bus budget. Same schema as robot.yaml (see its
# header); only the rate, the bus layout and the cycle-counted thresholds differ.
#
# Budget at 1 kHz (worst-case frames, 135 bits for 8 data bytes): 70 % of 1 Mbit/s is 700 bits per
# cycle and bus. One joint (command + reply) is 270 bits, so a bus carries at most 2 joints:
# 3 joints would be 6 x 135 x 1000 = 810 000 bit/s = 81 %, over budget even without sensors.
# The IMU (3 frames, 405 bits) and an F/T sensor (2 frames, 270 bits) do not fit beside 2 joints
# (945 and 810 bits), so the sensors get buses of their own: 8 buses (hal::kMaxBuses).
#   6 joint buses    2 joints       4 x 135 x 1000 = 540 000 bit/s = 54.0 % each
#   imu              IMU            3 x 135 x 1000 = 405 000 bit/s = 40.5 %
#   feet             l_foot+r_foot  4 x 135 x 1000 = 540 000 bit/s = 54.0 %
# With fewer buses, CAN FD or lower sensor rates (ft_sensors[].rate_hz) would be the way out.

robot: stride_biped
urdf: robot.urdf
loop_rate_hz: 1000
bus_load_budget: 0.70

buses:
  - {name: left_hip, interface: can0, bitrate_bps: 1000000, host_id: 0x000}
  - {name: left_thigh, interface: can1, bitrate_bps: 1000000, host_id: 0x000}
  - {name: left_ankle, interface: can2, bitrate_bps: 1000000, host_id: 0x000}
  - {name: right_hip, interface: can3, bitrate_bps: 1000000, host_id: 0x000}
  - {name: right_thigh, interface: can4, bitrate_bps: 1000000, host_id: 0x000}
  - {name: right_ankle, interface: can5, bitrate_bps: 1000000, host_id: 0x000}
  - {name: imu, interface: can6, bitrate_bps: 1000000, host_id: 0x000}
  - {name: feet, interface: can7, bitrate_bps: 1000000, host_id: 0x000}

imu: {bus: imu, base_id: 0x040}

ft_sensors:
  - {name: l_foot, bus: feet, base_id: 0x050}
  - {name: r_foot, bus: feet, base_id: 0x052}

plausibility:
  position_margin_rad: 0.2
  jump_slack_rad: 0.05

joints:
  - name: l_hip_yaw
    bus: left_hip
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
    bus: left_hip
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
    bus: left_thigh
    drive_id: 3
    direction: 1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: -1.8, position_max_rad: 0.6, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 200.0, kd: 4.0}
  - name: l_knee
    bus: left_thigh
    drive_id: 4
    direction: 1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: 0.0, position_max_rad: 2.2, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 200.0, kd: 4.0}
  - name: l_ankle_pitch
    bus: left_ankle
    drive_id: 5
    direction: 1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: -1.0, position_max_rad: 0.8, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 150.0, kd: 3.0}
  - name: l_ankle_roll
    bus: left_ankle
    drive_id: 6
    direction: 1
    zero_offset_rad: 0.0
    ranges: *ak70_10
    limits: {position_min_rad: -0.5, position_max_rad: 0.5, velocity_max_radps: 40.0, effort_max_Nm: 24.8}
    gains: {kp: 40.0, kd: 1.0}
  - name: r_hip_yaw
    bus: right_hip
    drive_id: 7
    direction: 1
    zero_offset_rad: 0.0
    ranges: *ak70_10
    limits: {position_min_rad: -0.8, position_max_rad: 0.5, velocity_max_radps: 40.0, effort_max_Nm: 24.8}
    gains: {kp: 40.0, kd: 1.0}
  - name: r_hip_roll
    bus: right_hip
    drive_id: 8
    direction: 1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: -0.8, position_max_rad: 0.4, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 200.0, kd: 4.0}
  - name: r_hip_pitch
    bus: right_thigh
    drive_id: 9
    direction: -1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: -1.8, position_max_rad: 0.6, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 200.0, kd: 4.0}
  - name: r_knee
    bus: right_thigh
    drive_id: 10
    direction: -1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: 0.0, position_max_rad: 2.2, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 200.0, kd: 4.0}
  - name: r_ankle_pitch
    bus: right_ankle
    drive_id: 11
    direction: -1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: -1.0, position_max_rad: 0.8, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 150.0, kd: 3.0}
  - name: r_ankle_roll
    bus: right_ankle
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

# Counted in cycles. 10 missed replies = 10 ms, well inside the drives' 25 ms command timeout.
thresholds:
  joint_missed_reads_max: 10
  imu_missed_reads_max: 10
  ft_missed_reads_max: 20
  deadline_misses_consecutive_max: 3

realtime:
  priority: 80
  cpu: 1

# The supervisor: robot.yaml's defaults, and its lowering on damping.
supervisor:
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
