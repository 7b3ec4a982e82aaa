# stride_biped: the simulator's side of the robot (read by sim_hal only, never by the firmware).
# Everything here is "the real world" for the controller: what the URDF cannot carry (rotor
# inertia, gear friction), contact behaviour, and the imperfections of drives and sensors.
# Actuator figures: README.md beside this file. Units are in the key names.

physics:
  # 0.5 ms: the drives' inner impedance loop runs at physics rate, and the stiffest joint
  # (ankle roll, AK70-10: armature 4.1e-3 kg·m² plus ~1e-3 of foot) at kp = 400 N·m/rad has
  # ω = sqrt(400 / 5e-3) ≈ 280 rad/s; semi-implicit Euler needs ω·h well below 2 (here 0.14).
  timestep_s: 0.0005
  # Semi-implicit Euler; MuJoCo integrates joint damping implicitly in it, so the damping below
  # never limits the step.
  integrator: euler
  solver_iterations: 50
  gravity_mps2: [0.0, 0.0, -9.81]

contact:
  # Rubber sole on a hard floor: sliding 1.0; small torsional/rolling friction (used with
  # condim 6 only).
  friction: [1.0, 0.01, 0.0001]
  # condim 3 (point contacts with sliding friction). A box sole gives up to 4 corner contacts,
  # enough for the CoP and to resist yaw through the corner forces.
  condim: 3
  # Contact time constant 5 ms (10 physics steps, MuJoCo asks for >= 2), critically damped:
  # stiff enough that the robot sinks < 1 mm standing, soft enough to be stable at 0.5 ms.
  solref: [0.005, 1.0]
  solimp: [0.9, 0.95, 0.001, 0.5, 2.0]
  # terrain.softness = 1 in a scenario: 40 ms time constant and a wide impedance transition,
  # i.e. a gym mat (the robot sinks about a centimetre).
  soft_solref: [0.04, 1.0]
  soft_solimp: [0.5, 0.95, 0.02, 0.5, 2.0]

# Actuator types. armature = J_rotor · N² (README: AK80-64 5.645e-5 · 64² = 0.2312 kg·m²,
# AK70-10 4.14e-5 · 10² = 4.14e-3 kg·m²); it is what makes stiff joint PD stable at 500 Hz
# command rate. Damping and friction loss are the README's starting values for the gearboxes
# (higher for the 64:1 planetary stage), to be replaced by identified ones.
# Thermal: copper loss P = loss · τ² with loss = R_phase / (K_t · N)²; K_t from KV
# (60 / (2π·KV)), R_phase of the motor class (~0.3 Ω AK80, ~0.26 Ω AK70, estimates);
# R and C lumped from the actuator mass (aluminium, ~400 J/(kg·K)).
actuators:
  ak80_64:
    armature_kgm2: 0.2312
    damping_Nms_per_rad: 0.5
    frictionloss_Nm: 0.5
    thermal:
      ambient_C: 25.0
      loss_W_per_Nm2: 0.0052   # 0.3 / (0.119 · 64)²: 12 W at the 48 N·m rated torque
      resistance_K_per_W: 2.0
      capacitance_J_per_K: 340.0
      error_above_C: 90.0
  ak70_10:
    armature_kgm2: 0.00414
    damping_Nms_per_rad: 0.1
    frictionloss_Nm: 0.1
    thermal:
      ambient_C: 25.0
      loss_W_per_Nm2: 0.285    # 0.26 / (0.0955 · 10)²: 20 W at the 8.3 N·m rated torque
      resistance_K_per_W: 2.5
      capacitance_J_per_K: 210.0
      error_above_C: 90.0

# Every actuated joint of the URDF, by name (a joint missing here is an error: MuJoCo would
# simulate it without rotor inertia). A joint may override any actuator value.
joints:
  l_hip_yaw: {actuator: ak70_10}
  l_hip_roll: {actuator: ak80_64}
  l_hip_pitch: {actuator: ak80_64}
  l_knee: {actuator: ak80_64}
  l_ankle_pitch: {actuator: ak80_64}
  l_ankle_roll: {actuator: ak70_10}
  r_hip_yaw: {actuator: ak70_10}
  r_hip_roll: {actuator: ak80_64}
  r_hip_pitch: {actuator: ak80_64}
  r_knee: {actuator: ak80_64}
  r_ankle_pitch: {actuator: ak80_64}
  r_ankle_roll: {actuator: ak70_10}

drives:
  timeout_s: 0.025            # MIT drives go limp ~25 ms after the last command
  latency_steps: 0            # per-drive delay, in physics steps (scenarios raise it)
  encoder_noise_rad: 0.0001   # 14-bit magnetic encoder at the output: ~0.0004 rad LSB, filtered
  velocity_noise_radps: 0.01  # differentiated encoder

imu:
  # A MEMS IMU after its start-up bias calibration (BMI088 class): gyro white noise
  # 0.014 °/s/√Hz over ~250 Hz ≈ 0.004 rad/s per sample; residual bias ~0.05 °/s, which the
  # AHRS yaw integrates (≈ 3 °/min): that is the drift localization has to correct.
  gyro_noise_radps: 0.004
  gyro_bias_radps: [0.0006, -0.0004, 0.0009]
  accel_noise_mps2: 0.02
  accel_bias_mps2: [0.01, -0.01, 0.02]
  ahrs:
    kp_per_s: 1.0          # roll/pitch follow gravity with a ~1 s time constant
    ki_per_s2: 0.02        # slowly learns the roll/pitch gyro bias (yaw is unobservable)
    accel_gate_mps2: 1.5   # no gravity correction while | |a| − g | exceeds this

ft:
  # Strain-gauge 6-axis sensor of the 1 kN class: ~0.3 N and 0.01 N·m noise, small offsets.
  force_noise_N: 0.3
  torque_noise_Nm: 0.01
  force_bias_N: [0.0, 0.0, 0.0]
  torque_bias_Nm: [0.0, 0.0, 0.0]

gantry:
  # A safety rope: 4 kN/m sags 7.5 cm under the 30.5 kg robot; damping ratio ≈ 1 for the
  # hanging robot (2·sqrt(k·m) ≈ 700); force-limited like a hoist (3× the weight).
  stiffness_N_per_m: 4000.0
  damping_Ns_per_m: 700.0
  rot_stiffness_Nm_per_rad: 300.0
  rot_damping_Nms_per_rad: 30.0
  max_force_N: 1000.0
  max_torque_Nm: 200.0
  hang_clearance_m: 0.03    # feet this far above the floor while hanging with straight legs

ground_truth:
  fall_pelvis_height_m: 0.30  # standing ≈ 0.58 m; below 0.30 m the robot is down
  touchdown_force_N: 40.0     # a foot carrying more than ~13 % of the weight is in contact
  liftoff_force_N: 10.0
  min_swing_s: 0.1            # unloaded at least this long before a touchdown counts as a step

standing:
  # `standing` start: the drives hold the posture with these gains from t = 0 until the
  # firmware's first command (which normally comes in the same period).
  hold_kp_Nm_per_rad: 300.0
  hold_kd_Nm_s_per_rad: 3.0
  # Simulated time before t = 0 in which the robot settles into the equilibrium of its joint
  # impedance under gravity (PostureHold has no gravity feed-forward yet: it sags ~0.08 rad in
  # pelvis pitch within the first second). The run then starts at rest.
  settle_s: 3.0
