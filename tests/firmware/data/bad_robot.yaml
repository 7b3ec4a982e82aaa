# A deliberately broken config for the stride-config-check test: joints[0].ranges.kp_max is not
# above kp_min.
robot: broken
urdf: ../../../firmware/robots/stride_biped/robot.urdf
loop_rate_hz: 500
buses:
  - {name: b0, interface: can0, bitrate_bps: 1000000, host_id: 0x000}
joints:
  - name: j0
    bus: b0
    drive_id: 1
    direction: 1
    zero_offset_rad: 0.0
    ranges: {p_min_rad: -12.5, p_max_rad: 12.5, v_min_radps: -8.0, v_max_radps: 8.0,
             kp_min: 0.0, kp_max: 0.0, kd_min: 0.0, kd_max: 5.0, tau_min_Nm: -144.0,
             tau_max_Nm: 144.0}
    limits: {position_min_rad: -1.0, position_max_rad: 1.0, velocity_max_radps: 5.0,
             effort_max_Nm: 100.0}
    gains: {kp: 0.0, kd: 1.0}
posture_hold:
  ramp_time_s: 1.0
  posture: {j0: 0.0}
thresholds:
  joint_missed_reads_max: 5
  imu_missed_reads_max: 5
  ft_missed_reads_max: 5
  deadline_misses_consecutive_max: 3
realtime: {priority: 80, cpu: -1}
