// Closed-form inverse kinematics of one 6-DoF leg (hip yaw-roll-pitch, knee pitch, ankle
// pitch-roll) for a desired pelvis_T_sole pose.
//
// Method: S. Kajita, H. Hirukawa, K. Harada, K. Yokoi, "Introduction to Humanoid Robotics",
// Springer 2014, sec. 2.5 (analytical inverse kinematics of a 6-DoF leg): the knee angle from the
// hip-ankle distance (law of cosines), the ankle pitch/roll from the hip position seen from the
// ankle, then hip yaw/roll/pitch from R_hip = R_foot Rx(q_ar)^T Ry(q_knee + q_ap)^T, whose
// Z-X-Y Euler angles they are. Derivation redone for this code (see leg_ik.cpp).
//
// Preconditions, checked at construction (std::runtime_error otherwise): at q = 0 the hip axes
// are +-z, +-x, +-y (base frame) and meet in one point, the knee axis is +-y, the ankle axes are
// +-y, +-x and meet in one point, and hip centre, knee axis and ankle centre lie on one vertical
// line (a straight leg). All numbers (hip offset, thigh and shank lengths, ankle-to-sole offset,
// axis signs, joint limits) are read from the RobotModel.
//
// Out of reach / out of limits: no NaN ever.
// - Too far (or too close): the knee is clamped straight (or fully bent) and the leg points at
//   the target: the result keeps the desired sole orientation and puts the ankle on the reachable
//   sphere nearest to the desired one. Flag kClampedReach.
// - A joint beyond its limit: joints are clamped, then a Levenberg-Marquardt refinement inside
//   the limits (projected steps, each accepted only if it lowers the cost) minimises
//   |p_err|^2 + (kOrientationWeight_m_rad * |theta_err|)^2 of the sole pose. Flag
//   kClampedJointLimit.
// Allocation free; solve() is const and can be called from the control cycle.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string_view>

#include "stride/control/robot_model.hpp"

namespace stride::control {

// Bit flags: kOk, or one or both reasons for not reaching the desired pose exactly.
// kInvalidTarget (a non-finite pose) comes alone; the joints are then set to 0 clamped to limits.
enum class IkStatus : std::uint8_t {
  kOk = 0,
  kClampedReach = 1,
  kClampedJointLimit = 2,
  kClampedReachAndJointLimit = 3,
  kInvalidTarget = 4,
};
constexpr bool reach_clamped(IkStatus s) { return (static_cast<unsigned>(s) & 1u) != 0u; }
constexpr bool joint_limit_clamped(IkStatus s) { return (static_cast<unsigned>(s) & 2u) != 0u; }

enum class LegSide { kLeft, kRight };

class LegIk {
 public:
  using LegJoints = Eigen::Matrix<double, 6, 1>;  // yaw, roll, pitch, knee, ankle pitch, roll
  using LegJacobian = Eigen::Matrix<double, 6, 6>;

  // 1 rad of sole tilt costs as much as 0.1 m of sole displacement in the limit refinement.
  static constexpr double kOrientationWeight_m_rad = 0.1;

  // Joints "<p>_hip_yaw" ... "<p>_ankle_roll" and frame "<p>_sole", p = l or r.
  LegIk(const RobotModel& model, LegSide side);
  // Explicit names: hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll; sole frame.
  LegIk(const RobotModel& model, const std::array<std::string_view, 6>& joint_names,
        std::string_view sole_frame);

  // Joint angles for pelvis_T_sole (pelvis = the model's base frame).
  IkStatus solve(const Eigen::Isometry3d& pelvis_T_sole, LegJoints& q_leg_rad) const;
  // Same, writing the six angles into a full joint vector at joint_indices().
  IkStatus solve_into(const Eigen::Isometry3d& pelvis_T_sole,
                      Eigen::Ref<Eigen::VectorXd> q_rad) const;

  // Leg forward kinematics and geometric Jacobian of the sole (rows linear then angular, in the
  // pelvis frame, reference point the sole origin), from the same geometry.
  Eigen::Isometry3d pelvis_T_sole(const LegJoints& q_leg_rad) const;
  void sole_jacobian(const LegJoints& q_leg_rad, LegJacobian& J) const;

  // Joint velocities for a desired sole twist [v; omega] (pelvis frame); false (qdot = 0) when
  // the leg Jacobian is singular (straight knee): the caller decides how to degrade.
  bool joint_velocities(const LegJoints& q_leg_rad, const Eigen::Matrix<double, 6, 1>& twist,
                        LegJoints& qdot_rad_s) const;

  const std::array<int, 6>& joint_indices() const { return joint_idx_; }
  const LegJoints& lower_rad() const { return lower_rad_; }
  const LegJoints& upper_rad() const { return upper_rad_; }
  double thigh_length_m() const { return thigh_m_; }
  double shank_length_m() const { return shank_m_; }
  const Eigen::Vector3d& pelvis_p_hip() const { return pelvis_p_hip_; }
  // The ankle centre seen from the sole frame (constant; e.g. (0, 0, 0.055) on stride_biped).
  Eigen::Vector3d sole_p_ankle() const { return sole_T_ankle_.translation(); }

 private:
  // Closed-form solution without limits; returns true if the reach had to be clamped.
  bool analytic(const Eigen::Isometry3d& pelvis_T_sole, LegJoints& q) const;
  // Pose of the ankle frame (base-aligned at q = 0, origin at the ankle centre).
  Eigen::Isometry3d pelvis_T_ankle(const LegJoints& q) const;
  void refine_within_limits(const Eigen::Isometry3d& pelvis_T_sole, LegJoints& q) const;
  double weighted_cost(const Eigen::Isometry3d& pelvis_T_sole, const LegJoints& q,
                       Eigen::Matrix<double, 6, 1>* err) const;

  std::array<int, 6> joint_idx_{};
  LegJoints sign_ = LegJoints::Ones();  // +1 if the URDF axis is the canonical one, else -1
  LegJoints lower_rad_ = LegJoints::Zero();
  LegJoints upper_rad_ = LegJoints::Zero();
  Eigen::Vector3d pelvis_p_hip_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d pelvis_p_knee0_ = Eigen::Vector3d::Zero();   // knee axis point at q = 0
  Eigen::Vector3d pelvis_p_ankle0_ = Eigen::Vector3d::Zero();  // ankle centre at q = 0
  double thigh_m_ = 0.0;
  double shank_m_ = 0.0;
  Eigen::Isometry3d sole_T_ankle_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d ankle_T_sole_ = Eigen::Isometry3d::Identity();
};

}  // namespace stride::control
