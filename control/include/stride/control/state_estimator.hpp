// Floating-base state estimate of a biped from joint encoders, an AHRS-type IMU and the two foot
// force/torque sensors: base pose and twist, centre of mass and its velocity, the DCM, per-foot
// ground wrench, CoP and contact, and the net ZMP.
//
// Method (leg odometry with a stationary stance foot, as in the kinematic base estimators of
// position-controlled humanoids, e.g. Kajita et al., "Introduction to Humanoid Robotics",
// Springer 2014, sec. 2.4 and 3.2; and ESCHER's estimator, Hopkins et al., Humanoids 2015,
// Sec. IV: IMU attitude + leg kinematics):
// - Attitude: the IMU's gyro is integrated (quaternion, pelvis frame; the IMU frame is mapped to
//   the pelvis through the URDF's fixed imu_link) and its tilt corrected toward a reference "up"
//   seen from the pelvis, a complementary filter (Mahony et al., IEEE TAC 2008, eq. 32-33, with
//   the reference swapped): a loaded foot resting flat on level ground (its CoP well inside the
//   sole) has its sole z axis vertical, which leg kinematics gives exactly; otherwise the AHRS
//   quaternion's tilt, slowly. The AHRS alone mistakes the horizontal accelerations of walking
//   for tilt (~0.02 rad, i.e. ~1 cm of CoM at z_c = 0.5 m).
// - Yaw (the AHRS's drifts: gyro bias, no magnetometer) is anchored on the feet: each foot in
//   contact has a world pose (x, y, z, yaw) held fixed while it stays in contact. The anchors'
//   yaw correction (load-weighted circular mean of anchor_yaw - yaw(R_att * pelvis_R_sole(q)))
//   pulls the gyro-integrated yaw with a PI loop (time constant yaw_anchor_time_s; its integral,
//   the gyro's yaw bias, is learnt only while standing still on both feet); world_R_pelvis =
//   Rz(delta) * R_att (a rotation about world z keeps the tilt).
// - Anchors: a foot that touches down is anchored where the kinematics put it and, while another
//   foot still carries the robot, follows the kinematics until it has settled (loaded or after
//   settle_time_s: a landing foot still rolls and bounces). Once it has settled it is the only
//   reference (prefer_newest_anchor): the foot it takes over from is unloading, and in double
//   support such a foot twists and slides (the two legs of a position-controlled robot fight).
// - Base position: the weighted mean of anchor_p - world_R_pelvis * pelvis_p_sole(q) over the
//   reference feet.
// - Base velocity: the stance foot does not move, 0 = v_base + omega x (p_sole - p_base)
//   + R J_sole(q) qdot, omega from the gyro. CoM velocity c_dot = J_com nu (the base columns
//   written out: v_base + omega x (c - p_base) + R J_com,q qdot), then a first-order low-pass.
// - DCM xi = c + c_dot / omega with omega = sqrt(g / z_c) (ESCHER Eq. 2; z_c: the walking
//   controller's CoM height), horizontal.
// - CoP per foot from the F/T sensor (foot_wrench.hpp), net ZMP = force-weighted mean of the
//   loaded feet's CoPs on the ground.
// At start (or reset) the base is put at the given world (x, y), with the IMU's yaw and the feet
// in contact (both, if none is loaded yet) resting on z = 0.
//
// Real-time contract: update() is allocation free (the model and Jacobians are sized at
// construction).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>

#include "stride/control/foot_wrench.hpp"
#include "stride/control/footstep.hpp"
#include "stride/control/robot_model.hpp"

namespace stride::control {

struct ImuInput {
  Eigen::Quaterniond world_q_imu = Eigen::Quaterniond::Identity();  // AHRS orientation
  Eigen::Vector3d gyro_imu_radps = Eigen::Vector3d::Zero();         // IMU frame
  bool valid = false;
};

struct FtInput {
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();  // sensor frame
  Eigen::Vector3d torque_Nm = Eigen::Vector3d::Zero();
  bool valid = false;
};

// Everything measured in one cycle. Joints in the model's order; the caller sizes the vectors
// once (num_joints) and refills them every cycle.
struct SensorInput {
  double t_s = 0.0;
  Eigen::VectorXd q_rad;
  Eigen::VectorXd dq_radps;
  bool joints_valid = false;
  ImuInput imu{};
  std::array<FtInput, 2> ft{};  // index: Side (left 0, right 1)
};

// Link and frame names the estimator looks up in the model.
struct EstimatorFrames {
  std::string imu = "imu_link";
  std::array<std::string, 2> sole{"l_sole", "r_sole"};
  std::array<std::string, 2> ft_sensor{"l_ft_sensor", "r_ft_sensor"};
  std::array<std::string, 2> foot{"l_foot", "r_foot"};  // the mass below each sensor
};

struct StateEstimatorParams {
  double com_height_m = 0.50;            // z_c for omega (the walking controller's)
  double com_velocity_cutoff_hz = 10.0;  // low-pass on c_dot; <= 0: unfiltered
  // Tilt: gyro integration corrected toward the "up" of a loaded flat foot with this time
  // constant (<= 0: never; level ground assumed), else toward the AHRS's with the other.
  double kinematic_tilt_time_s = 0.05;
  double ahrs_tilt_time_s = 1.0;
  double flat_foot_min_share = 0.2;       // of the weight, for a foot to count as resting flat
  double flat_foot_cop_margin_m = 0.015;  // its CoP this far inside the sole edges (not rolling)
  double foot_length_m = 0.22;
  double foot_width_m = 0.11;
  // A landing foot's anchor follows the kinematics until it carries this share of the weight or
  // has been in contact this long.
  double settle_load_share = 0.4;
  double settle_time_s = 0.1;
  // Yaw follows the gyro, pulled toward the feet anchors' yaw with this time constant (0: the
  // anchors' yaw directly).
  double yaw_anchor_time_s = 0.3;
  bool prefer_newest_anchor = true;  // see StateEstimator::update
  double still_rate_radps = 0.05;    // standing still (gyro bias learning) below this rate
  FootWrenchParams contact{};
  EstimatorFrames frames{};
};

struct FootEstimate {
  Eigen::Isometry3d world_T_sole = Eigen::Isometry3d::Identity();  // kinematics, estimated base
  Pose2 anchor{};  // held world pose (x, y, yaw) while in contact
  double anchor_z_m = 0.0;
  bool anchored = false;  // in contact and its anchor is set
  bool settled = false;   // its anchor is held (not still following a landing)
  double contact_since_s = 0.0;
  double weight = 0.0;  // share in the base estimate, [0, 1]
  FootWrench wrench{};
  Eigen::Vector2d cop_world_m = Eigen::Vector2d::Zero();
  bool contact() const { return wrench.contact; }
};

struct EstimatedState {
  bool valid = false;  // initialised and fed with valid joints and IMU
  double t_s = 0.0;
  Eigen::Isometry3d world_T_pelvis = Eigen::Isometry3d::Identity();
  Eigen::Vector3d pelvis_velocity_mps = Eigen::Vector3d::Zero();            // world
  Eigen::Vector3d pelvis_angular_velocity_radps = Eigen::Vector3d::Zero();  // world
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_velocity_mps = Eigen::Vector3d::Zero();  // filtered
  double omega_radps = 0.0;
  Eigen::Vector2d dcm_m = Eigen::Vector2d::Zero();
  std::array<FootEstimate, 2> feet{};
  Eigen::Vector2d zmp_m = Eigen::Vector2d::Zero();
  bool zmp_valid = false;
  double total_fz_N = 0.0;
  double tilt_rad = 0.0;            // pelvis z axis from the vertical
  double yaw_correction_rad = 0.0;  // added to the IMU's yaw

  const FootEstimate& foot(Side s) const { return feet[static_cast<int>(s)]; }
  Pose2 base_pose() const;  // pelvis projected on the ground
};

class StateEstimator {
 public:
  // Throws std::runtime_error when a frame named in params.frames is missing.
  StateEstimator(const RobotModel& model, const StateEstimatorParams& params);

  // The next update() re-initialises: base at world_p_base_xy, feet on z = 0.
  void reset(const Eigen::Vector2d& world_p_base_xy = Eigen::Vector2d::Zero());

  const EstimatedState& update(const SensorInput& in);

  const EstimatedState& state() const { return s_; }
  const StateEstimatorParams& params() const { return params_; }
  // The model after the last update(): measured joints, base at the identity (pelvis frame).
  const RobotModel& model() const { return model_; }

 private:
  void initialise(const std::array<Eigen::Isometry3d, 2>& pelvis_T_sole,
                  const Eigen::Matrix3d& world_R_pelvis_imu);

  RobotModel model_;
  StateEstimatorParams params_;
  double gravity_mps2_;
  int imu_frame_ = -1;
  std::array<int, 2> sole_frame_{};
  std::array<int, 2> sensor_frame_{};
  Eigen::Matrix3d pelvis_R_imu_ = Eigen::Matrix3d::Identity();
  Eigen::Quaterniond attitude_ = Eigen::Quaterniond::Identity();  // world_R_pelvis, own yaw
  double yaw_rate_correction_ = 0.0;  // rad/s: the gyro's yaw bias, learnt from the anchors
  std::array<FootWrenchEstimator, 2> wrench_;
  Eigen::MatrixXd J_com_;
  std::array<Eigen::MatrixXd, 2> J_sole_;
  Eigen::Vector2d reset_xy_ = Eigen::Vector2d::Zero();
  bool initialised_ = false;
  double last_t_s_ = 0.0;
  EstimatedState s_{};
};

}  // namespace stride::control
