// Joint references of a position-controlled biped from task-space references: CoM position and
// velocity, pelvis orientation, both sole poses and twists, and the desired contact forces.
//
// - CoM through the pelvis: the pelvis position is found by fixed-point iteration,
//   p <- p + (c_des - c_model(p, q(p))), where q(p) is the closed-form leg IK of both soles seen
//   from the pelvis and c_model the model's CoM (S. Kajita et al., "Introduction to Humanoid
//   Robotics", Springer 2014, sec. 2.7 and 3.5: the legs' own mass makes the CoM move differently
//   from the waist, and the waist is corrected until the whole-body CoM is where the pattern wants
//   it). The iteration converges fast because the CoM moves almost one to one with the pelvis;
//   it is warm-started from the last offset between pelvis and CoM, so one or two iterations
//   suffice in the control cycle.
// - Joint velocities from the sole twists relative to the pelvis (LegIk::joint_velocities),
//   with the pelvis velocity corrected once so that J_com nu matches the desired CoM velocity.
// - Feed-forward torque, quasi-static: S^T tau + J_c^T f = g(q) with the desired contact
//   wrenches f (force at the desired CoP of each loaded foot), i.e. for each leg joint
//   tau = g_j(q) - sum_feet (J_sole^T w_sole)_j: the stance legs carry the body's weight through
//   the ground forces, a swing leg only holds up its own links (Featherstone, "Rigid Body
//   Dynamics Algorithms", 2008, ch. 2 and 5: the joint-space statics with contact forces).
//   For a swing leg, M_leg(q) qddot_des is added (its joint-space inertia from the links' point
//   masses, J^T m J, plus the rotor inertia; velocity-product terms neglected): a fast swing
//   otherwise lags its trajectory by tens of millimetres with position gains alone.
//
// Real-time contract: solve() is allocation free.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "stride/control/footstep.hpp"
#include "stride/control/leg_ik.hpp"
#include "stride/control/robot_model.hpp"

namespace stride::control {

struct ContactForce {
  bool active = false;
  Eigen::Vector3d force_world_N = Eigen::Vector3d::Zero();  // ground on the foot
  Eigen::Vector3d cop_world_m = Eigen::Vector3d::Zero();    // where it acts
};

struct WholeBodyTarget {
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Matrix3d world_R_pelvis = Eigen::Matrix3d::Identity();
  Eigen::Vector3d pelvis_angular_velocity_radps = Eigen::Vector3d::Zero();  // world
  std::array<Eigen::Isometry3d, 2> world_T_sole{Eigen::Isometry3d::Identity(),
                                                Eigen::Isometry3d::Identity()};  // by Side
  std::array<Eigen::Matrix<double, 6, 1>, 2> sole_twist_world{
      Eigen::Matrix<double, 6, 1>::Zero(), Eigen::Matrix<double, 6, 1>::Zero()};  // [v; omega]
  std::array<ContactForce, 2> contact{};
  // Legs whose inertia gets a feed-forward torque M_leg(q) qddot_des (the swing leg: a stance
  // leg's acceleration is the body's, which the contact forces already account for).
  std::array<bool, 2> inertial_feed_forward{false, false};
  double dt_s = 0.0;  // since the last solve(), for qddot_des by differences; 0: no inertial term
};

struct WholeBodyParams {
  int com_iterations = 3;  // at most; stops earlier below the tolerance
  double com_tolerance_m = 1e-4;
  // Reflected rotor inertia J_rotor N^2 per leg joint (hip yaw, hip roll, hip pitch, knee,
  // ankle pitch, ankle roll): the URDF cannot carry it, and on high-ratio drives it is as large as
  // the leg's own inertia. Defaults: stride_biped's AK70-10 (4.14e-3) and AK80-64 (0.2312).
  std::array<double, 6> rotor_inertia_kgm2{4.14e-3, 0.2312, 0.2312, 0.2312, 0.2312, 4.14e-3};
  double acceleration_cutoff_hz = 20.0;  // low-pass on qddot_des
  double max_acceleration_radps2 = 200.0;
};

struct WholeBodySolution {
  Eigen::VectorXd q_rad;  // model order
  Eigen::VectorXd dq_radps;
  Eigen::VectorXd tau_ff_Nm;
  Eigen::Isometry3d world_T_pelvis = Eigen::Isometry3d::Identity();
  Eigen::Vector3d pelvis_velocity_mps = Eigen::Vector3d::Zero();
  double com_error_m = 0.0;  // |c_des - c_model| after the iterations
  int iterations = 0;
  std::array<IkStatus, 2> ik{IkStatus::kOk, IkStatus::kOk};
  std::array<bool, 2> velocity_ok{true, true};  // false: singular leg, its qdot is 0
  Eigen::VectorXd ddq_radps2;                   // filtered desired joint accelerations
};

class WholeBodyReference {
 public:
  explicit WholeBodyReference(const RobotModel& model, const WholeBodyParams& params = {});

  const WholeBodySolution& solve(const WholeBodyTarget& target);
  // Forget the warm start (the next solve starts from the model's CoM offset at q = 0).
  void reset();

  const WholeBodySolution& solution() const { return out_; }
  // The model at the last solution (desired pelvis pose and joints).
  const RobotModel& model() const { return model_; }
  const LegIk& leg(Side s) const { return legs_[static_cast<int>(s)]; }
  // The CoM seen from the pelvis at the last solution (the warm start of the next).
  const Eigen::Vector3d& pelvis_p_com() const { return pelvis_p_com_; }

 private:
  void leg_velocities(const WholeBodyTarget& t, const Eigen::Vector3d& v_pelvis);
  // tau += M_leg(q) qddot for leg i: point masses of its links (J_com,i^T m_i J_com,i) plus the
  // rotor inertia on the diagonal.
  void add_leg_inertia(int leg);

  RobotModel model_;
  WholeBodyParams params_;
  std::array<LegIk, 2> legs_;
  std::array<int, 2> sole_frame_{};
  Eigen::Vector3d pelvis_p_com_ = Eigen::Vector3d::Zero();  // warm start, pelvis frame
  bool warm_ = false;
  Eigen::VectorXd g_;
  Eigen::MatrixXd J_;
  Eigen::MatrixXd J_com_;
  Eigen::VectorXd nu_;
  Eigen::VectorXd dq_prev_;
  bool have_prev_ = false;
  WholeBodySolution out_;
};

}  // namespace stride::control
