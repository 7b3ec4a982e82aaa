# stride_biped, 12 joints at 500 Hz: the configuration the firmware and the simulator load.
# Loaded by stride::firmware::load_robot_config() (firmware/include/stride/firmware/config.hpp);
# check it with `stride-config-check robot.yaml`. Strict: every key below is required unless
# marked (optional), unknown keys and duplicate keys are errors, and every error names the key's
# path, e.g. "joints[3].ranges.kp_max: must be > kp_min (got 0; kp_min is 0)".
# SI units, suffix in the key. Integers are decimal or 0x-hex. Numbers must not be quoted.
#
# Schema
#   robot                 name
#   urdf                  path, relative to this file
#   loop_rate_hz          control cycle rate, (0, 10000]
#   bus_load_budget       (optional, 0.70) worst-case load allowed on every bus, (0, 1]
#   buses[]               name (referenced below), interface (can0..., one per bus, <= 15 chars),
#                         bitrate_bps (<= 1000000),
#                         host_id (11-bit id every drive on the bus replies on)
#   joints[]              name (URDF joint), bus (a bus name), drive_id (1..255, unique; byte 0 of its
#                         replies), direction (+1/-1), zero_offset_rad (drive reading at joint
#                         zero: q = direction * (p_drive - zero_offset_rad)),
#                         reply_bytes (optional, 8: 6..8),
#                         ranges {p_min_rad p_max_rad v_min_radps v_max_radps kp_min kp_max
#                                 kd_min kd_max tau_min_Nm tau_max_Nm}: the drive's MIT ranges,
#                         limits {position_min_rad position_max_rad velocity_max_radps
#                                 effort_max_Nm}: calibrated joint-side limits,
#                         gains {kp kd}: posture-hold impedance (within ranges)
#   imu                   (optional) bus, base_id (3 ids), rate_hz (optional, 0 = loop rate)
#   ft_sensors[]          (optional) name, bus, base_id (2 ids), rate_hz (optional, 0 = loop rate)
#   plausibility          (optional) position_margin_rad (0.2), jump_slack_rad (0.05): replies
#                         this far outside the limits, or jumping further than velocity_max allows
#                         plus the slack, are rejected
#   posture_hold          ramp_time_s (0 = no ramp), enter_motor_mode (optional, true),
#                         posture {<joint name>: q_rad, for every joint}
#   thresholds            joint_missed_reads_max, imu_missed_reads_max, ft_missed_reads_max,
#                         deadline_misses_consecutive_max (consecutive counts before a fault)
#   realtime              priority (SCHED_FIFO 1..99), cpu (-1 = not pinned)
#   supervisor            (optional; defaults in brackets) the `stride` executable's safety layer
#                         (firmware/include/stride/firmware/supervisor.hpp):
#                         ramp_time_s [2] arming ramp, measured posture -> posture_hold.posture;
#                         arm_probe_timeout_s [0.2] every drive must answer within it when arming;
#                         arm_position_margin_rad [0.05] tolerance beyond the limits when arming;
#                         position_limit_margin_rad [0.1] beyond the limits by more: fault;
#                         limit_violation_cycles [2] cycles over a position/speed/torque limit;
#                         temperature_max_C [80]; implausible_replies_max [3] rejected replies of
#                         one drive within implausible_window_s [1]: fault; tilt_max_rad [0.8];
#                         arm_tilt_max_rad [0.3] arming refused beyond this pelvis tilt (the ramp
#                         does not balance: re-arm a robot folded on open ground from the gantry);
#                         lowered_descent_max_mps [1] in (0, 10]: a robot let down whose pelvis
#                         descends faster (the IMU's estimate) is reported dropped, not lowered;
#                         command_timeout_s [0.5] open-ended walk_velocity not renewed: stand;
#                         still_velocity_radps [0.1], still_time_s [0.3], shutdown_timeout_s [5]:
#                         shutdown damps until every joint is that still, then exits motor mode;
#                         black_box_s [5] seconds of cycle data kept; time-outs and windows are
#                         in (0, 60] s, still_time_s in [0, 60], margins in [0, 0.5] rad,
#                         temperature_max_C in (0, 200], still_velocity_radps in (0, 10];
#                         damping_kd {<joint>: kd} (N m s/rad, > 0, within the drive's kd range;
#                         default joints[].gains.kd): the damping every fault switches to, kp = 0;
#                         lowering on damping (with the walking controller, which computes the
#                         weight support): lowered_posture {<joint>: q_rad, within its limits;
#                         joints left out get no velocity reference} reached over lower_time_s
#                         [2] by the damping's velocity reference while the weight is carried,
#                         which also closes on the path's position at lowering_tracking_per_s
#                         [0; 1/s, <= 20], support_hold_s [0.5] more, then the support fades over
#                         support_fade_s [3] (0: damping alone, no support); after a fault that
#                         lost a drive the support is held until shutdown or re-arm
#
# Bus budget (every frame counted worst case with bit stuffing, Davis et al. 2007: 135 bits for
# 8 data bytes; see hal/include/stride/hal/bus_load.hpp). Per joint per cycle one command and one
# reply: 270 bits. At 500 Hz a 70 % budget is 1400 bits per cycle and bus, i.e. at most 5 joints,
# or 3 joints and the IMU (3 frames, 405 bits). Six joints and their sensors on each of two
# buses would be 17 x 135 x 500 = 1 147 500 bit/s, 115 % of 1 Mbit/s: four buses, one per half leg.
#   left_hip    3 joints + IMU     (6 + 3) x 135 x 500 = 607 500 bit/s = 60.75 %
#   left_lower  3 joints + l_foot  (6 + 2) x 135 x 500 = 540 000 bit/s = 54.0 %
#   right_hip   3 joints            6      x 135 x 500 = 405 000 bit/s = 40.5 %
#   right_lower 3 joints + r_foot  (6 + 2) x 135 x 500 = 540 000 bit/s = 54.0 %
#
# Drive ids are unique on the whole robot (not just per bus): a drive plugged into the wrong bus
# then shows up as unknown_id_frames instead of silently driving another joint.
# The right leg's pitch drives are mounted mirrored (direction -1). Zero offsets are 0 here: the
# simulated drives are calibrated; on hardware, read p_drive with the joint at its URDF zero.

robot: stride_biped
urdf: robot.urdf
loop_rate_hz: 500
bus_load_budget: 0.70

buses:
  - {name: left_hip, interface: can0, bitrate_bps: 1000000, host_id: 0x000}
  - {name: left_lower, interface: can1, bitrate_bps: 1000000, host_id: 0x000}
  - {name: right_hip, interface: can2, bitrate_bps: 1000000, host_id: 0x000}
  - {name: right_lower, interface: can3, bitrate_bps: 1000000, host_id: 0x000}

imu: {bus: left_hip, base_id: 0x040}

ft_sensors:
  - {name: l_foot, bus: left_lower, base_id: 0x050}
  - {name: r_foot, bus: right_lower, base_id: 0x052}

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
    bus: left_hip
    drive_id: 3
    direction: 1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: -1.8, position_max_rad: 0.6, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 200.0, kd: 4.0}
  - name: l_knee
    bus: left_lower
    drive_id: 4
    direction: 1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: 0.0, position_max_rad: 2.2, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 200.0, kd: 4.0}
  - name: l_ankle_pitch
    bus: left_lower
    drive_id: 5
    direction: 1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: -1.0, position_max_rad: 0.8, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 150.0, kd: 3.0}
  - name: l_ankle_roll
    bus: left_lower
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
    bus: right_hip
    drive_id: 9
    direction: -1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: -1.8, position_max_rad: 0.6, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 200.0, kd: 4.0}
  - name: r_knee
    bus: right_lower
    drive_id: 10
    direction: -1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: 0.0, position_max_rad: 2.2, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 200.0, kd: 4.0}
  - name: r_ankle_pitch
    bus: right_lower
    drive_id: 11
    direction: -1
    zero_offset_rad: 0.0
    ranges: *ak80_64
    limits: {position_min_rad: -1.0, position_max_rad: 0.8, velocity_max_radps: 5.7, effort_max_Nm: 120.0}
    gains: {kp: 150.0, kd: 3.0}
  - name: r_ankle_roll
    bus: right_lower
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

# Counted in cycles. 5 missed replies = 10 ms, well inside the drives' 25 ms command timeout.
thresholds:
  joint_missed_reads_max: 5
  imu_missed_reads_max: 5
  ft_missed_reads_max: 10
  deadline_misses_consecutive_max: 3

realtime:
  priority: 80
  cpu: 1

# The supervisor. Damping on a fault is kp = 0 with these kd, plus the weight support and the
# lowering path below: the robot folds onto its feet instead of dropping (pelvis descent <= 1 m/s,
# checked in simulation by tests/supervisor, on the gantry and on open ground). Every joint gets the
# drives' largest kd: it is all that slows a robot the support cannot carry.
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
  lowered_descent_max_mps: 1.0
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

# The walking controller (firmware/include/stride/firmware/control_config.hpp; parsed by
# firmware/src/control_config.cpp; the modules are in control/). Optional section: without it the
# controller's built-in defaults (the same values as here) apply. Keys marked (optional) may be
# left out; everything else in the section is required.
#   com_height_m            LIPM CoM height z_c above the ground: omega = sqrt(g / z_c). Checked
#                           against the URDF: with the feet at the stepping limits' corners the
#                           knees stay bent >= 0.6 rad (at most 0.513 m with this robot's limits;
#                           control/stance_reach.hpp)
#   startup_blend_s         (optional, 1.0) posture hold -> walking controller blend
#   damping_kd_Nm_s_per_rad (optional, 2.0) Damp / EStop / fall: kp 0, this kd
#   open_velocity_horizon_s (optional, 2.0) steps planned ahead for an open-ended velocity command
#   standing_recentre_s, gain_blend_s, touchdown_blend_s, joint_limit_margin_rad (optional)
#   gait                    step_duration_s, double_support_s (default timing of velocity and
#                           goal walking, and of footstep plans that give none), step_height_m;
#                           (optional) nominal_width_m, planning_fraction, initial_transfer_s,
#                           final_transfer_s, goal_path (turn_walk_turn | direct)
#   toe_off                 (optional) ESCHER's toe-off: enabled (true); limit_margin_rad (0.05,
#                           >= joint_limit_margin_rad): the trailing knee or ankle pitch this close
#                           to a limit at the end of the double support lifts its heel;
#                           max_pitch_rad (0.4) about the toe line; release_s (0.15, < half the
#                           single support): the swing brings the foot back flat
#   step_adjustment         (optional) ESCHER's step adjustment (Eq. 5, step_adjustment.hpp): in
#                           single support the swing target moves by the horizontal DCM error
#                           beyond deadband_m (0.05; m) times gain (1.0, the paper's), projected
#                           onto the sector around the stance sole (min_radius_m 0.14,
#                           max_radius_m 0.40 > min_radius_m, half_angle_rad 1.3 about its outward
#                           axis) and the stepping limits; the steps still queued move with an
#                           adjusted step; enabled (true)
#   trajectory_following    (optional) closed-loop trajectory following from localization
#                           (Moulard et al. Algorithm 1, trajectory_correction.hpp): enabled
#                           (true); frame (pelvis): the model frame the localization measures,
#                           carried to the pelvis by the kinematics of each estimate's stamp;
#                           bound {forward_m 0.05, lateral_m 0.04, yaw_rad 0.1} per two steps;
#                           target_samples (4) / decide_lead_s (0.03): decide in double support
#                           with that many estimates since the touchdown, else this long before
#                           it ends; window_max_s (1.0); deadband_m, deadband_rad (0.002);
#                           zmp_margin_m (0); com_cubic (true: the CoM reshaped by Eq. 7's cubic
#                           during the ZMP shift, over at least com_min_window_s (0.6), a
#                           correction whose ZMP leaves the support, or that moves a step out
#                           of the stepping limits, halved up to zmp_halvings (2) times; false:
#                           the DCM replanned over the corrected footholds);
#                           drift_gain (0: the paper's proportional correction;
#                           in [0, 1]: the share of each error integrated into the anticipated
#                           drift); pool_s (0: estimates since the touchdown only; else pooled
#                           over pool_s across touchdowns); final_max_corrections (3; 0: off;
#                           standing after the plan, the error pooled over final_pool_s (1.0) after
#                           final_settle_s (0.5) is corrected by two steps in place when above
#                           final_threshold_m (0.008) or final_threshold_rad (0.01), at most this
#                           many times, each pair halved to the stepping limits, not bounded); gate {max_age_s 0.5, chi2_gate 11.34
#                           (99 %, 3 dof), prior_m 0.03, prior_rad 0.03, slip_accept_s 0.5,
#                           slip_min_samples 4, filter_gain 0.5} (localization_gate.hpp)
#   planner                 (optional) cop_inward_shift_m (ESCHER: 0.02)
#   swing                   (optional) apex_fraction, lowering_height_m, lowering_speed_mps,
#                           max_overtravel_m
#   stabilizer              kp_per_s, ki_per_s2 (ESCHER: 3, 1); (optional) integral_limit_m_s,
#                           integral_leak_time_s, support_margin_m
#   admittance              (optional) ankle CoP damping and CoM admittance (cop_admittance.hpp)
#   estimator               (optional) contact_on_N, contact_off_N, com_velocity_cutoff_hz,
#                           touchdown_force_N (the state machine's)
#   com_offset              (optional) time_constant_s [1], still_speed_max_mps [0.02],
#                           offset_max_m [0.05; 0 = off]: the model CoM's error learnt while
#                           standing (com_offset_estimator.hpp), for the supervisor's weight support
#   weight_support          (optional) that support (weight_support.hpp): contact_min_N [20] a foot
#                           carries weight above it (1..1000), contact_touch_N [5] a foot touches
#                           the ground above it (0..contact_min_N): a dead drive's position from
#                           the chain through both feet holds while they touch, and the touching
#                           foot is loaded to spare it; com_velocity_gain [1] 0 puts the CoP
#                           under the CoM, 1 on the DCM (0..2), contact_height_tol_m [0.01] a sole
#                           this close to the lowest counts as down (0.001..0.1),
#                           friction_coefficient [0.5] the foot-ground friction cone that moving
#                           a dead drive's load onto the other joints stays in (0.05..2)
#   fall                    max_tilt_rad, max_dcm_distance_m; (optional) min_duration_s
#   stepping_limits         (optional) stepping_limits.hpp's SteppingLimitsParams, key by key
#   gains                   stance, swing: {hip_yaw, hip_roll, hip_pitch, knee, ankle_pitch,
#                           ankle_roll}: {kp, kd} for both legs, within the drives' MIT ranges
# Stance gains are stiff (the legs carry a 30 kg inverted pendulum whose gravity stiffness
# m g z_c is ~150 N·m/rad; the feed-forward carries the static torque); the swing leg is softer
# and gets an inertia feed-forward. Hip yaw is stiff enough that the swing leg's reaction does
# not twist the pelvis. Tuned in lockstep simulation (tests/walking_scenarios).
control:
  com_height_m: 0.50
  startup_blend_s: 1.0
  damping_kd_Nm_s_per_rad: 2.0
  gait:
    step_duration_s: 0.8
    double_support_s: 0.2
    step_height_m: 0.05
    nominal_width_m: 0.20
    initial_transfer_s: 0.6
    final_transfer_s: 0.6
    goal_path: turn_walk_turn
  toe_off: {enabled: true, limit_margin_rad: 0.05, max_pitch_rad: 0.4, release_s: 0.15}
  # Above the DCM error of the undisturbed walks (max 0.036 m, the brisk walk with the model
  # mismatch; RMS 0.005-0.020 m): they never adjust a step.
  step_adjustment: {enabled: true, deadband_m: 0.05, gain: 1.0, min_radius_m: 0.14,
                    max_radius_m: 0.40, half_angle_rad: 1.3}
  trajectory_following:
    enabled: true
    frame: pelvis
    bound: {forward_m: 0.05, lateral_m: 0.04, yaw_rad: 0.1}
    # Beyond the paper: the drift integral (a systematic ~1 cm per step, paper 001) and the
    # error pooled over 0.8 s of estimates across touchdowns (trajectory_correction.hpp).
    drift_gain: 0.3
    pool_s: 0.8
    gate: {max_age_s: 0.5, chi2_gate: 11.34, prior_m: 0.02, prior_rad: 0.02, slip_accept_s: 0.5,
           slip_min_samples: 4}
  planner: {cop_inward_shift_m: 0.02}
  # COMAN balance recovery (paper 002). attitude_compliance: the pelvis/feet reference follows mu
  # times the IMU pitch and roll (0: off), averaged over filter_s. disturbance: d = Delta_com +
  # k_s dDelta_com/dt, a recovery step while standing when |d| > d_max_m, then t_wait_s before the
  # next. stepping_strategy: the swing foot's annular sector (half angle beta_rad, l_min_m..l_max_m
  # between the sole centres), P = x0 + lambda d, penalty delta_m on two steps, durations of one
  # step and of a two-step sequence, the share of each step in double support. Scaled from
  # COMAN's 42 deg, 0.14, 0.245 m, delta 0.10 m: every length times 1.35, so that the whole inner
  # arc keeps the feet min_width (0.14 m) apart across (0.14 / cos 42 deg = 0.188 m); a uniform
  # scale keeps the paper's decision map (with P far away only directions matter): a frontal push
  # gives one step (two would gain l_min sin beta = 0.127 m < delta), a lateral one two
  # (l_max - l_min = 0.14 m > delta).
  attitude_compliance: {mu: 0.25, filter_s: 0.02}
  disturbance: {enabled: true, k_s: 0.13, d_max_m: 0.01, t_wait_s: 0.15}
  stepping_strategy: {beta_rad: 0.733, l_min_m: 0.19, l_max_m: 0.33, lambda: 300.0, delta_m: 0.135,
                      single_step_s: 0.7, two_step_s: 1.0, double_support_fraction: 0.3,
                      two_steps_enabled: true}
  swing: {lowering_height_m: 0.0, lowering_speed_mps: 0.1, max_overtravel_m: 0.02}
  stabilizer: {kp_per_s: 3.0, ki_per_s2: 1.0, integral_limit_m_s: 0.05, support_margin_m: 0.01}
  # COMAN's stabilizer (paper 002): ankle CoP damping D per axis, and the CoM admittance K_com.
  admittance: {roll_damping_Nms_per_rad: 100.0, pitch_damping_Nms_per_rad: 100.0,
               ankle_leak_time_s: 1.0, max_ankle_offset_rad: 0.15, min_loaded_force_N: 30.0,
               com_gain_per_s: 1.0, com_leak_time_s: 1.0, max_com_offset_m: 0.05}
  estimator: {contact_on_N: 50.0, contact_off_N: 12.0, com_velocity_cutoff_hz: 10.0}
  weight_support: {contact_min_N: 20.0, contact_touch_N: 5.0, com_velocity_gain: 1.0,
                   contact_height_tol_m: 0.01, friction_coefficient: 0.5}
  fall: {max_tilt_rad: 0.6, max_dcm_distance_m: 0.25}
  gains:
    stance:
      hip_yaw: {kp: 200.0, kd: 2.0}
      hip_roll: {kp: 400.0, kd: 5.0}
      hip_pitch: {kp: 400.0, kd: 5.0}
      knee: {kp: 400.0, kd: 5.0}
      ankle_pitch: {kp: 400.0, kd: 5.0}
      ankle_roll: {kp: 150.0, kd: 1.5}
    swing:
      hip_yaw: {kp: 150.0, kd: 1.5}
      hip_roll: {kp: 150.0, kd: 3.0}
      hip_pitch: {kp: 150.0, kd: 3.0}
      knee: {kp: 150.0, kd: 3.0}
      ankle_pitch: {kp: 80.0, kd: 2.0}
      ankle_roll: {kp: 30.0, kd: 0.8}

# Telemetry and commands over Fast DDS (comms/; optional section: these are the defaults). ROS 2
# names: DDS topic rt/stride/<name> is /stride/<name>, types stride_msgs/msg/* (comms/msg).
#   enabled          (true) false: no Fast DDS at all
#   domain_id        DDS domain, 0..232
#   interfaces       IPv4 addresses UDP may use; [127.0.0.1]: this machine only (add the robot's
#                    LAN address to be seen from elsewhere)
#   shared_memory    same-machine transport (true)
#   socket_buffer_bytes  UDP send and receive buffers per socket: 0 (the kernel's default, about
#                    208 KiB) or 65536..2^30; the kernel caps it at net.core.rmem_max / wmem_max
#   heartbeat_period_s  how often a reliable writer with unacknowledged samples asks its readers
#                    what they miss: how soon a lost sample is repaired (0.1), and one reply
#                    from every reader each time (0.001..10)
#   ring_capacity    snapshots the real-time thread may queue for the publisher (16..65536); when
#                    full, a cycle's snapshot is dropped and counted (rt/stride/comms_status)
#   history_s        writer history, seconds at each topic's rate: what a late or briefly slow
#                    reliable reader (stride-record) can still get
#   rates_hz         per periodic topic: the loop rate divided by a whole number (500, 250, 100,
#                    50, ...); 0: off. joint_states, imu, estimator, controller, cycle_timing,
#                    supervisor; comms_status (wall clock, 0..100). Events (footsteps,
#                    step_corrections, faults, command_results) are sent as they happen.
#   commands         max_age_s, max_future_s: a command stamped further from the robot's clock is
#                    stale (e-stop and damp excepted); localization_max_age_s for estimates
dds:
  domain_id: 0
  interfaces: [127.0.0.1]
  shared_memory: true
  ring_capacity: 1024
  history_s: 2.0
  rates_hz: {joint_states: 500, imu: 500, estimator: 500, controller: 500, cycle_timing: 500,
             supervisor: 50, comms_status: 1}
  commands: {max_age_s: 0.5, max_future_s: 0.05, localization_max_age_s: 1.0}
