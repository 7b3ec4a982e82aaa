// Rigid-body kinematic model of a floating-base robot loaded from URDF: forward kinematics of
// every link frame, geometric frame Jacobians, centre of mass, CoM Jacobian and the generalized
// gravity vector.
//
// Method: recursive forward kinematics over the kinematic tree and geometric Jacobian columns
// J_j = [a_j x (p - o_j); a_j] for each revolute joint j supporting the frame (R. Featherstone,
// "Rigid Body Dynamics Algorithms", Springer 2008, ch. 4; B. Siciliano et al., "Robotics:
// Modelling, Planning and Control", Springer 2009, sec. 3.1). The CoM Jacobian and gravity
// vector use subtree masses: column j of J_com is (M_sub_j / M) a_j x (c_sub_j - o_j), the
// mass-weighted sum of the link-CoM Jacobians (S. Kajita et al., "Introduction to Humanoid
// Robotics", Springer 2014, ch. 2 and 3: Jacobians, centre of mass and its Jacobian).
//
// Conventions (all documented once here, used by every method):
// - Frames are the URDF links (except a root link named `world`). Poses are `world_T_<frame>`.
//   The base is the child of `world` (its `floating` joint's origin, the simulator's initial
//   pose, is ignored: world_T_base is an input of update()) or else the URDF root link.
// - Generalized velocity nu (size 6 + n): [v_base (3), omega_base (3), qdot (n)], where v_base is
//   the linear velocity of the base-frame origin and omega_base the angular velocity of the base,
//   both expressed in the world frame. Joints are in the model's joint order.
// - Jacobian rows: linear velocity of the frame origin (3), then angular velocity (3), both in
//   world coordinates: twist_world = J * nu.
// - Gravity: g(q) = dV/dq along nu, V = -M * gravity . c. It is the term of
//   M(q) nu_dot + h(q, nu) + g(q) = S^T tau + J_c^T f; holding still needs S^T tau + J_c^T f = g.
//
// Real-time contract: every method except the constructors and the name lookups is allocation
// free (a test proves it). No I/O, no clocks, no globals. Errors at load time throw
// std::runtime_error with the reason; per-cycle calls do not throw.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace stride::control {

// Position, velocity and effort limits of the revolute joints, in the model's joint order.
struct JointLimits {
  Eigen::VectorXd lower_rad;
  Eigen::VectorXd upper_rad;
  Eigen::VectorXd velocity_rad_s;
  Eigen::VectorXd effort_nm;
};

class RobotModel {
 public:
  // The order used when no explicit joint order is given: left leg then right leg, hip to ankle.
  static constexpr std::array<std::string_view, 12> kCanonicalJointNames = {
      "l_hip_yaw", "l_hip_roll", "l_hip_pitch", "l_knee", "l_ankle_pitch", "l_ankle_roll",
      "r_hip_yaw", "r_hip_roll", "r_hip_pitch", "r_knee", "r_ankle_pitch", "r_ankle_roll"};

  static constexpr double kStandardGravity_m_s2 = 9.80665;

  // Loads from URDF text / a URDF file. `joint_order` lists every movable (revolute or
  // continuous) joint once, defining the layout of q; empty means kCanonicalJointNames.
  // Throws std::runtime_error on parse errors, unsupported joints (prismatic, planar, a floating
  // joint other than the root one), joints missing from / unknown to `joint_order`.
  static RobotModel from_urdf_string(const std::string& urdf_xml,
                                     std::span<const std::string> joint_order = {});
  static RobotModel from_urdf_file(const std::string& path,
                                   std::span<const std::string> joint_order = {});

  // ---- structure (construction-time constants) ----
  int num_joints() const { return num_joints_; }
  int num_dofs() const { return 6 + num_joints_; }
  int num_frames() const { return static_cast<int>(frames_.size()); }
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  const JointLimits& joint_limits() const { return limits_; }
  double total_mass() const { return total_mass_kg_; }
  int base_frame_index() const { return 0; }
  const std::string& frame_name(int frame_idx) const { return frames_[frame_idx].name; }
  int parent_frame(int frame_idx) const { return frames_[frame_idx].parent; }
  // Index of the frame (link) that joint `joint_idx` moves, i.e. the joint's child link.
  int joint_child_frame(int joint_idx) const { return joint_frame_[joint_idx]; }
  // The link's own mass and CoM in its frame (not its subtree's): e.g. the foot's weight, which a
  // force/torque sensor above it measures as an offset.
  double link_mass_kg(int frame_idx) const { return frames_[frame_idx].mass_kg; }
  const Eigen::Vector3d& link_com_local(int frame_idx) const {
    return frames_[frame_idx].com_local;
  }

  // Construction-time lookups (linear search over names): -1 when absent.
  int frame_index(std::string_view name) const;
  int joint_index(std::string_view name) const;
  // As above but throw std::runtime_error naming the missing frame / joint.
  int require_frame(std::string_view name) const;
  int require_joint(std::string_view name) const;

  // Gravity acceleration in the world frame; default (0, 0, -kStandardGravity_m_s2).
  void set_gravity(const Eigen::Vector3d& gravity_world_m_s2) {
    gravity_world_ = gravity_world_m_s2;
  }
  const Eigen::Vector3d& gravity() const { return gravity_world_; }

  // ---- per cycle ----
  // Computes every frame pose, joint axis and the CoM. q_rad has num_joints() entries.
  void update(const Eigen::Isometry3d& world_T_base,
              const Eigen::Ref<const Eigen::VectorXd>& q_rad);

  // Results of the last update().
  const Eigen::Isometry3d& world_T_frame(int frame_idx) const { return world_T_frame_[frame_idx]; }
  const Eigen::Vector3d& com_world() const { return com_world_; }
  const Eigen::VectorXd& q_rad() const { return q_rad_; }
  // Joint axis (unit) and a point on it, in the world frame.
  const Eigen::Vector3d& joint_axis_world(int joint_idx) const { return axis_world_[joint_idx]; }
  Eigen::Vector3d joint_origin_world(int joint_idx) const {
    return world_T_frame_[joint_frame_[joint_idx]].translation();
  }

  // J (6 x num_dofs()) of the frame origin, conventions above. Every entry is written.
  void frame_jacobian(int frame_idx, Eigen::Ref<Eigen::MatrixXd> J) const;
  // Twist [v; omega] of the frame origin in world coordinates for generalized velocity nu.
  Eigen::Matrix<double, 6, 1> frame_velocity(int frame_idx,
                                             const Eigen::Ref<const Eigen::VectorXd>& nu) const;
  // J_com (3 x num_dofs()): c_dot = J_com * nu.
  void com_jacobian(Eigen::Ref<Eigen::MatrixXd> J_com) const;
  // Generalized gravity vector g(q) (num_dofs()), conventions above.
  void gravity_torques(Eigen::Ref<Eigen::VectorXd> g) const;

 private:
  struct Frame {
    std::string name;
    int parent = -1;  // frame index, -1 for the base
    int joint = -1;   // joint index into q, -1 for a fixed joint (or the base)
    Eigen::Isometry3d parent_T_joint = Eigen::Isometry3d::Identity();  // URDF joint origin
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();                   // in the joint frame
    double mass_kg = 0.0;
    Eigen::Vector3d com_local = Eigen::Vector3d::Zero();  // CoM in the link frame
  };

  RobotModel() = default;

  std::vector<Frame> frames_;  // topological order: a parent precedes its children; 0 = base
  std::vector<std::string> joint_names_;
  std::vector<int> joint_frame_;  // joint index -> child frame index
  // Joints supporting each frame: indices support_[support_begin_[f] .. support_begin_[f+1]).
  std::vector<int> support_;
  std::vector<int> support_begin_;
  std::vector<double> subtree_mass_kg_;  // per frame, the frame and all its descendants
  JointLimits limits_;
  int num_joints_ = 0;
  double total_mass_kg_ = 0.0;
  Eigen::Vector3d gravity_world_{0.0, 0.0, -kStandardGravity_m_s2};

  // Per-cycle state, sized at construction.
  Eigen::VectorXd q_rad_;
  std::vector<Eigen::Isometry3d> world_T_frame_;
  std::vector<Eigen::Vector3d> axis_world_;        // per joint
  std::vector<Eigen::Vector3d> subtree_mass_com_;  // per frame: sum m_i c_i (world), subtree
  Eigen::Vector3d com_world_ = Eigen::Vector3d::Zero();
};

}  // namespace stride::control
