// Joint torques that carry a robot's weight through its loaded feet at a measured posture: the
// feed-forward the supervisor adds to its damping setpoints (kp 0, kd > 0) so that a robot on the
// ground is lowered instead of folding under its own weight.
//
// Statics of a floating base with contacts (Featherstone, "Rigid Body Dynamics Algorithms", 2008,
// ch. 2 and 5, as in whole_body_reference.hpp): holding still needs S^T tau + J_c^T f = g(q), so
// for each leg joint tau = g_j(q) - sum_feet (J_sole^T w_sole)_j. The ground forces f are chosen
// here: vertical, summing to the robot's weight, shared between the feet by where the CoM lies
// between them (the measured loads only say which feet touch), and acting where the whole weight's
// centre of pressure is the CoM's ground projection (the zero-moment condition of a robot at rest,
// S. Kajita et al., "Introduction to Humanoid Robotics", Springer 2014, sec. 3.2), moved ahead
// along the CoM's horizontal velocity to the divergent component of motion xi = c + c_dot / omega
// when com_velocity_gain is 1 (J. Englsberger et al., "Three-dimensional bipedal walking control
// based on divergent component of motion", IEEE T-RO 2015, eq. 5 and 9: with the CoP on xi, xi
// stands still and the CoM comes to rest on it at the rate omega). That is damping of the CoM's
// motion, not a position servo: a robot that was moving when the fault came is brought to rest over
// its feet instead of carried over their edge by its momentum. Both feet's CoPs move by the same
// offset from their sole centres, clamped into the soles. The CoM velocity comes from the joint
// velocities with the most loaded sole held still on the ground.
//
// The CoM the CoP is placed by may be corrected by the model's error (com_offset_estimator.hpp):
// with the model's CoM a centimetre off, the CoP on the model's DCM leaves a constant moment that
// the DCM damping turns into a steady drift off the feet.
//
// Why this shape and not the torques measured when the fault began: a constant torque holds the
// joints but not the balance (the robot topples rigidly, measured in session 5); torques recomputed
// from the measured posture keep the ankles carrying the CoM wherever it goes, so the damping alone
// decides how fast the robot moves, and the supervisor fades the support out to let it down.
//
// No foot loaded (hanging in a gantry): each leg holds only its own links (g_j(q)).
//
// Without one of its sensors (a fault says the IMU or an F/T sensor went stale): the statics only
// need the gravity's direction and the feet on the ground, and a robot being lowered stands on
// flat soles on level ground, so either can come from the leg kinematics instead. The attitude is
// the one that puts the most loaded sole level; the feet on the ground are those whose soles lie
// within contact_height_tol_m of the lowest, at the IMU's attitude (the flat-ground contact
// assumption of kinematic contact detection: the heights are exact where the sole is flat).
// Without one of its drives (a drive that fell silent, reports an error, overheats or sits on a
// bus that went down): that joint delivers no torque, so the ground forces are changed until it
// needs none, where the other foot can take the difference. The change is the smallest (weighted:
// moments, i.e. CoP shifts, before load shifts before horizontal forces) that keeps the total
// wrench on the robot and zeroes the lost joints' torques: an equality-constrained least-squares
// problem, solved by its normal equations with the constraints as stiff penalties. It is applied as
// far as the contacts allow (each foot's load positive, its CoP in its sole, its friction within
// a cone). A lost joint's position, when its replies stopped, is found again from the closed chain
// through the ground: the feet where they were when it last answered, the other leg's joints
// measured (a Gauss-Newton fit of least change); for a foot that landed since, the ground the
// other sole stands on (flat ground: the soles coplanar).
// Real-time contract: compute() and the contact and attitude functions are allocation free and do
// not throw.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>

#include "stride/control/robot_model.hpp"

namespace stride::control {

// Joints whose drives deliver no torque: bit j for the model's joint j (the first 64 joints).
using JointSet = std::uint64_t;
constexpr JointSet joint_bit(int j) { return j >= 0 && j < 64 ? JointSet{1} << j : 0; }

struct WeightSupportParams {
  double foot_length_m = 0.22;  // the sole rectangle the CoP is clamped into
  double foot_width_m = 0.11;
  double contact_min_N = 20.0;  // a foot carries weight above this normal load
  // A foot touches the ground above this normal load (at most contact_min_N): enough to keep a
  // chain closed through the ground, see contacts_touching().
  double contact_touch_N = 5.0;
  double com_velocity_gain = 1.0;      // 0: CoP under the CoM; 1: on the DCM
  double contact_height_tol_m = 0.01;  // kinematic contacts: this close to the lowest sole
  double friction_coefficient = 0.5;   // the cone the lost joints' redistribution stays in
};

// The feet that carry weight, and the one held still to measure the CoM's velocity (the most
// loaded, or the lowest).
struct SoleContacts {
  std::array<bool, 2> loaded{};  // left, right
  int still = 0;
};

struct WeightSupportResult {
  bool ok = false;                                        // false: inputs not finite, tau is zero
  int loaded_feet = 0;                                    // 0, 1 or 2
  Eigen::Vector3d com_world_m = Eigen::Vector3d::Zero();  // base at the origin, IMU attitude
  Eigen::Vector3d com_velocity_mps = Eigen::Vector3d::Zero();  // the loaded sole held still
  // Where the CoM's ground projection had to be moved to lie in the soles (0: it lies in them).
  double cop_clamp_m = 0.0;
  // Lost joints: the share of the redistribution the contacts allowed (1: all, the lost joints
  // need no torque; 0: none, or no lost joint in a loaded leg while the other foot is loaded), and
  // the largest torque a lost joint would still have needed.
  double redistribution = 0.0;
  double lost_torque_Nm = 0.0;
};

class WeightSupport {
 public:
  // `model` is copied (its per-cycle buffers are this object's). Frames: the soles (left, right)
  // and the IMU's. Throws std::runtime_error for a frame the model lacks, std::invalid_argument
  // for non-positive foot dimensions.
  WeightSupport(const RobotModel& model, const std::array<std::string_view, 2>& sole_frames,
                std::string_view imu_frame, const WeightSupportParams& params);

  // q_rad, dq_radps: the model's joint order; world_q_imu: the IMU's attitude; fz_N: the measured
  // normal load of the left and right foot (ground on foot, N), which decides the feet in contact.
  // tau_Nm: num_joints() entries.
  const WeightSupportResult& compute(const Eigen::Ref<const Eigen::VectorXd>& q_rad,
                                     const Eigen::Ref<const Eigen::VectorXd>& dq_radps,
                                     const Eigen::Quaterniond& world_q_imu,
                                     const std::array<double, 2>& fz_N,
                                     Eigen::Ref<Eigen::VectorXd> tau_Nm);
  // The same with the feet on the ground given (e.g. from contacts_from_kinematics()), and the
  // model CoM's error (true minus model, in the pelvis heading frame: com_offset_estimator.hpp)
  // added to the CoM the CoP is placed by.
  // `lost`: joints that deliver no torque; their tau_Nm entries are the torque they would still
  // have needed (0 once the redistribution is complete) and are not to be commanded.
  const WeightSupportResult& compute_with_contacts(
      const Eigen::Ref<const Eigen::VectorXd>& q_rad,
      const Eigen::Ref<const Eigen::VectorXd>& dq_radps, const Eigen::Quaterniond& world_q_imu,
      const SoleContacts& contacts, const Eigen::Vector2d& com_offset_heading_m,
      Eigen::Ref<Eigen::VectorXd> tau_Nm, JointSet lost = 0);

  // The right sole's pose in the left sole's frame at the posture (identity for non-finite or
  // missized joints): recorded while every joint answers, so that a position that stops coming
  // can be found again from the other leg while both feet stay where they were.
  Eigen::Isometry3d left_T_right_sole(const Eigen::Ref<const Eigen::VectorXd>& q_rad);
  // The positions of the joints in `unknown`, all in one leg, that put the soles at
  // `left_T_right` from each other (the closed chain through the ground: exact for up to six
  // joints of the leg), starting from and written into q_rad. False (q_rad unchanged) when the
  // unknown joints are in both legs or none, or for non-finite inputs or results.
  bool fit_unknown_by_closure(Eigen::Ref<Eigen::VectorXd> q_rad,
                              const Eigen::Isometry3d& left_T_right, JointSet unknown);
  // The positions of the joints in `unknown`, all in one leg, that put its sole flat on the
  // ground the other sole stands on (coplanar soles: its height above that sole's plane and its
  // tilt from it zero; flat ground), starting from and written into q_rad: for a foot that landed
  // after the joint stopped answering, when no record of the feet's poses exists. The plane fixes
  // three of the sole's six coordinates: a joint that only turns the sole within it (a hip yaw)
  // keeps its last position. False (q_rad unchanged) as fit_unknown_by_closure(), and when the
  // soles cannot be put within tolerance of one plane (a foot on its edge, a step, a stone).
  bool fit_unknown_by_ground(Eigen::Ref<Eigen::VectorXd> q_rad, JointSet unknown);
  // The joints between the pelvis and sole `side` (0 left, 1 right).
  JointSet leg_joints(int side) const { return side == 0 || side == 1 ? leg_[side] : 0; }
  // The leg (0 left, 1 right) that all of `joints` belong to; -1 when they are in both or none.
  int leg_of(JointSet joints) const;

  // Feet above contact_min_N of normal load (non-finite loads: not loaded).
  SoleContacts contacts_from_loads(const std::array<double, 2>& fz_N) const;
  // Feet above contact_touch_N, as loaded: for a lost joint whose position comes from the closed
  // chain. A robot brought to rest with its CoM over one foot unloads the other below
  // contact_min_N while it still stands where it stood; sparing a dead joint of the loaded leg
  // needs that foot to carry again, and the chain through it stays closed while it touches.
  SoleContacts contacts_touching(const std::array<double, 2>& fz_N) const;
  // Feet whose soles lie within contact_height_tol_m of the lowest at the posture and attitude;
  // none for non-finite inputs.
  SoleContacts contacts_from_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q_rad,
                                        const Eigen::Quaterniond& world_q_imu);
  // The IMU's attitude with sole `side` (0 left, 1 right) level, heading zero; identity for
  // non-finite joints or a bad side.
  Eigen::Quaterniond attitude_with_sole_level(const Eigen::Ref<const Eigen::VectorXd>& q_rad,
                                              int side);

  const RobotModel& model() const { return model_; }

 private:
  // A usable attitude (finite, not the zero quaternion), and the pelvis' pose it gives, base at the
  // origin.
  static bool attitude_ok(const Eigen::Quaterniond& world_q_imu);
  Eigen::Isometry3d pelvis_at(const Eigen::Quaterniond& world_q_imu) const;

  RobotModel model_;
  WeightSupportParams params_;
  // The lost joints' torques zeroed by changing the feet's wrenches (both loaded), as far as the
  // contacts allow; returns the share applied.
  double redistribute(JointSet lost, std::array<Eigen::Matrix<double, 6, 1>, 2>& wrench);

  std::array<int, 2> sole_{-1, -1};
  std::array<JointSet, 2> leg_{};
  std::array<Eigen::MatrixXd, 2> J_sole_;
  int imu_ = -1;
  Eigen::Matrix3d pelvis_R_imu_ = Eigen::Matrix3d::Identity();
  Eigen::VectorXd g_;
  Eigen::MatrixXd J_;
  Eigen::MatrixXd J_com_;
  Eigen::VectorXd nu_;
  Eigen::VectorXd q_fit_;
  WeightSupportResult out_;
};

}  // namespace stride::control
