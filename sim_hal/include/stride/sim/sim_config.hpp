// The simulator's side of a robot (firmware/robots/<robot>/sim.yaml): what the URDF cannot carry
// (rotor inertia, joint damping and friction, contact parameters), the physics step, and the
// default sensor and drive imperfections. The controller never reads this file: everything in it
// is "the real world" as far as the firmware is concerned.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>

namespace stride::sim {

// First-order thermal model of a drive: copper loss P = loss_W_per_Nm2 · τ² heats one lumped
// thermal mass C that leaks to ambient through R:  C dT/dt = P − (T − T_amb) / R.
struct ThermalParams {
  double ambient_C = 25.0;
  double loss_W_per_Nm2 = 0.0;         // R_phase / (K_t · N)² of the motor and gear
  double resistance_K_per_W = 2.0;     // winding to ambient
  double capacitance_J_per_K = 300.0;  // lumped heat capacity of the actuator
  double error_above_C = 90.0;         // the drive's error byte reports over-temperature above
};

// Per-joint physical parameters that MuJoCo needs and URDF has no place for.
struct JointPhysics {
  std::string actuator;              // name of the actuator type it was taken from
  double armature_kgm2 = 0.0;        // reflected rotor inertia J_r · N²
  double damping_Nms_per_rad = 0.0;  // viscous friction of motor + gear
  double frictionloss_Nm = 0.0;      // Coulomb friction of motor + gear
  ThermalParams thermal{};
};

// Imperfections of one simulated drive.
struct DriveSimParams {
  double timeout_s = 0.025;           // limp (kp = kd = τ = 0) this long after the last command
  int latency_steps = 0;              // frames take effect (and are answered) n physics steps late
  double encoder_noise_rad = 0.0;     // Gaussian, on the reported position
  double velocity_noise_radps = 0.0;  // Gaussian, on the reported velocity
};

struct ImuSimParams {
  double gyro_noise_radps = 0.0;            // Gaussian std per sample
  std::array<double, 3> gyro_bias_radps{};  // constant, IMU frame
  double accel_noise_mps2 = 0.0;
  std::array<double, 3> accel_bias_mps2{};
  // Mahony-style AHRS without magnetometer: accelerometer corrects roll/pitch only.
  double ahrs_kp_per_s = 1.0;         // proportional gain of the gravity correction
  double ahrs_ki_per_s2 = 0.0;        // integral gain (bias estimation on roll/pitch)
  double ahrs_accel_gate_mps2 = 1.5;  // no correction while | |a| − g | exceeds this
};

struct FtSimParams {
  double force_noise_N = 0.0;
  double torque_noise_Nm = 0.0;
  std::array<double, 3> force_bias_N{};
  std::array<double, 3> torque_bias_Nm{};
};

struct ContactParams {
  std::array<double, 3> friction{1.0, 0.01, 0.0001};  // sliding, torsional, rolling
  int condim = 3;
  std::array<double, 2> solref{0.005, 1.0};  // time constant s, damping ratio
  std::array<double, 5> solimp{0.9, 0.95, 0.001, 0.5, 2.0};
  // Contact parameters of terrain.softness = 1 (softness interpolates between solref/solimp above
  // and these).
  std::array<double, 2> soft_solref{0.04, 1.0};
  std::array<double, 5> soft_solimp{0.5, 0.95, 0.02, 0.5, 2.0};
};

// The harness of a gantry: a spring-damper from an anchor to the pelvis, like a safety rope with
// a hoist, limited in force like a real one.
struct GantryParams {
  double stiffness_N_per_m = 4000.0;
  double damping_Ns_per_m = 400.0;
  double rot_stiffness_Nm_per_rad = 300.0;
  double rot_damping_Nms_per_rad = 30.0;
  double max_force_N = 1000.0;
  double max_torque_Nm = 200.0;
  double hang_clearance_m = 0.03;  // feet above the ground while hanging
};

struct SimConfig {
  std::string source_path;  // for messages

  double timestep_s = 0.0005;
  std::string integrator = "euler";  // euler | implicit
  int solver_iterations = 50;
  std::array<double, 3> gravity_mps2{0.0, 0.0, -9.81};

  ContactParams contact{};
  std::map<std::string, JointPhysics> joints;  // by joint name; every actuated joint
  DriveSimParams drive{};
  ImuSimParams imu{};
  FtSimParams ft{};
  GantryParams gantry{};

  // Ground-truth thresholds.
  double fall_pelvis_height_m = 0.30;       // below: fell
  double contact_force_touchdown_N = 40.0;  // foot loaded above this: in contact (touchdown)
  double contact_force_liftoff_N = 10.0;    // foot unloaded below this: in the air
  double min_swing_s = 0.1;  // a touchdown counts as a step after at least this long unloaded
  // The drives' hold gains at t = 0 in a `standing` start, until the firmware's first command.
  double standing_hold_kp = 300.0;
  double standing_hold_kd = 3.0;
  // `standing` start: before t = 0 the robot is simulated this long with its drives holding the
  // posture, then its velocities are zeroed and the clock starts. "Already holding the posture"
  // means resting in the compliant equilibrium of the joint impedance under gravity, not in the
  // kinematic posture, which a PD without gravity feed-forward sags away from within ~1 s.
  double standing_settle_s = 3.0;
};

// Loads and validates sim.yaml; throws firmware::ConfigError naming the offending key (unknown
// keys included).
SimConfig load_sim_config(const std::string& path);

}  // namespace stride::sim
