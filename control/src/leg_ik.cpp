// Closed-form 6-DoF leg IK (Kajita et al., "Introduction to Humanoid Robotics", sec. 2.5); see
// leg_ik.hpp for the contract.
//
// Derivation used here (canonical angles t1..t6 about z, x, y, y, y, x; leg straight along -z at
// t = 0; A thigh, B shank; r = R_ankle^T (p_hip - p_ankle), the hip seen from the ankle frame):
//   r = Rx(-t6) Ry(-t4 - t5) [ (0,0,A) + Ry(t4) (0,0,B) ]
//     = Rx(-t6) Ry(-t5) w,  w = (-A sin t4, 0, A cos t4 + B)
// |r|^2 = A^2 + B^2 + 2AB cos t4                      -> knee t4 = acos(...), t4 >= 0
// Ry(-t5) w = |r| (sin(b - t5), 0, cos(b - t5)),  b = -atan2(A sin t4, A cos t4 + B)
// Rx(-t6) (ux, 0, uz) = (ux, uz sin t6, uz cos t6)    -> ankle roll t6, ankle pitch t5 = b -
// atan2(ux, uz) R_hip = R_ankle Rx(t6)^T Ry(t4 + t5)^T = Rz(t1) Rx(t2) Ry(t3)  -> Z-X-Y Euler
// angles.
#include "stride/control/leg_ik.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stride::control {
namespace {

constexpr int kYaw = 0, kRoll = 1, kPitch = 2, kKnee = 3, kAnklePitch = 4, kAnkleRoll = 5;
constexpr double kGeometryTol = 1e-9;

[[noreturn]] void fail(const std::string& what) {
  throw std::runtime_error("stride::control::LegIk: " + what);
}

// Canonical joint axes at q = 0: hip yaw z, hip roll x, hip pitch y, knee y, ankle pitch y,
// ankle roll x.
Eigen::Vector3d canonical_axis(int i) {
  switch (i) {
    case kYaw:
      return Eigen::Vector3d::UnitZ();
    case kRoll:
    case kAnkleRoll:
      return Eigen::Vector3d::UnitX();
    default:
      return Eigen::Vector3d::UnitY();
  }
}

// Midpoint of the shortest segment between two lines and its length (construction time).
Eigen::Vector3d line_intersection(const Eigen::Vector3d& p1, const Eigen::Vector3d& d1,
                                  const Eigen::Vector3d& p2, const Eigen::Vector3d& d2,
                                  double* gap_m) {
  const Eigen::Vector3d w = p1 - p2;
  const double b = d1.dot(d2);
  const double denom = 1.0 - b * b;  // unit directions
  if (denom < 1e-12) fail("two axes that must intersect are parallel");
  const double t = (b * d2.dot(w) - d1.dot(w)) / denom;
  const double s = (d2.dot(w) - b * d1.dot(w)) / denom;
  const Eigen::Vector3d c1 = p1 + t * d1;
  const Eigen::Vector3d c2 = p2 + s * d2;
  *gap_m = (c1 - c2).norm();
  return 0.5 * (c1 + c2);
}

double distance_to_line(const Eigen::Vector3d& x, const Eigen::Vector3d& p,
                        const Eigen::Vector3d& d) {
  const Eigen::Vector3d v = x - p;
  return (v - v.dot(d) * d).norm();
}

// Rotation about a canonical axis through a point: x -> R x + (p - R p).
Eigen::Isometry3d screw(const Eigen::Vector3d& axis, const Eigen::Vector3d& point, double angle) {
  Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
  E.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  E.translation() = point - E.linear() * point;
  return E;
}

Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R_des, const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R_des * R.transpose());
  return aa.angle() * aa.axis();
}

}  // namespace

LegIk::LegIk(const RobotModel& model, LegSide side)
    : LegIk(model,
            side == LegSide::kLeft
                ? std::array<std::string_view, 6>{"l_hip_yaw", "l_hip_roll", "l_hip_pitch",
                                                  "l_knee", "l_ankle_pitch", "l_ankle_roll"}
                : std::array<std::string_view, 6>{"r_hip_yaw", "r_hip_roll", "r_hip_pitch",
                                                  "r_knee", "r_ankle_pitch", "r_ankle_roll"},
            side == LegSide::kLeft ? "l_sole" : "r_sole") {}

LegIk::LegIk(const RobotModel& model, const std::array<std::string_view, 6>& joint_names,
             std::string_view sole_frame) {
  // Geometry at q = 0 with the base at the origin: a private copy keeps `model` untouched.
  RobotModel zero = model;
  zero.update(Eigen::Isometry3d::Identity(), Eigen::VectorXd::Zero(model.num_joints()));
  const int sole = zero.require_frame(sole_frame);

  std::array<Eigen::Vector3d, 6> origin;
  for (int i = 0; i < 6; ++i) {
    joint_idx_[i] = zero.require_joint(joint_names[i]);
    const Eigen::Vector3d& a = zero.joint_axis_world(joint_idx_[i]);
    sign_[i] = a.dot(canonical_axis(i)) >= 0.0 ? 1.0 : -1.0;
    if ((a - sign_[i] * canonical_axis(i)).norm() > kGeometryTol) {
      fail("joint '" + std::string(joint_names[i]) +
           "' axis at q = 0 is not along the expected base axis (hip z-x-y, knee y, ankle y-x)");
    }
    origin[i] = zero.joint_origin_world(joint_idx_[i]);
    lower_rad_[i] = model.joint_limits().lower_rad[joint_idx_[i]];
    upper_rad_[i] = model.joint_limits().upper_rad[joint_idx_[i]];
  }
  // The chain must be exactly these joints in this order from the base to the sole.
  for (int f = sole, expected = 5; f >= 0; f = zero.parent_frame(f)) {
    for (int j = 0; j < model.num_joints(); ++j) {
      if (zero.joint_child_frame(j) != f) continue;
      if (expected < 0 || j != joint_idx_[expected]) {
        fail("the joints between the base and '" + std::string(sole_frame) +
             "' are not exactly hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll");
      }
      --expected;
    }
    if (zero.parent_frame(f) < 0 && expected != -1) {
      fail(std::string(sole_frame) + " is not moved by all six leg joints");
    }
  }

  double gap = 0.0;
  pelvis_p_hip_ = line_intersection(origin[kRoll], canonical_axis(kRoll), origin[kPitch],
                                    canonical_axis(kPitch), &gap);
  if (gap > kGeometryTol ||
      distance_to_line(pelvis_p_hip_, origin[kYaw], canonical_axis(kYaw)) > kGeometryTol) {
    fail("hip yaw, roll and pitch axes do not meet in one point");
  }
  pelvis_p_ankle0_ = line_intersection(origin[kAnklePitch], canonical_axis(kAnklePitch),
                                       origin[kAnkleRoll], canonical_axis(kAnkleRoll), &gap);
  if (gap > kGeometryTol) fail("ankle pitch and roll axes do not meet in one point");
  if ((pelvis_p_hip_ - pelvis_p_ankle0_).head<2>().norm() > kGeometryTol) {
    fail("the ankle centre is not vertically below the hip centre at q = 0");
  }
  // The knee axis (along y) must cross the hip-ankle line.
  if (std::abs(origin[kKnee].x() - pelvis_p_hip_.x()) > kGeometryTol) {
    fail("the knee axis does not cross the hip-ankle line at q = 0");
  }
  pelvis_p_knee0_ << pelvis_p_hip_.x(), pelvis_p_hip_.y(), origin[kKnee].z();
  thigh_m_ = pelvis_p_hip_.z() - pelvis_p_knee0_.z();
  shank_m_ = pelvis_p_knee0_.z() - pelvis_p_ankle0_.z();
  if (!(thigh_m_ > 1e-6 && shank_m_ > 1e-6)) fail("thigh or shank length is not positive");

  Eigen::Isometry3d pelvis_T_ankle0 = Eigen::Isometry3d::Identity();
  pelvis_T_ankle0.translation() = pelvis_p_ankle0_;
  sole_T_ankle_ = zero.world_T_frame(sole).inverse() * pelvis_T_ankle0;
  ankle_T_sole_ = sole_T_ankle_.inverse();
}

bool LegIk::analytic(const Eigen::Isometry3d& pelvis_T_sole, LegJoints& q) const {
  const Eigen::Isometry3d pelvis_T_ankle = pelvis_T_sole * sole_T_ankle_;
  const Eigen::Matrix3d& R7 = pelvis_T_ankle.linear();
  const Eigen::Vector3d r = R7.transpose() * (pelvis_p_hip_ - pelvis_T_ankle.translation());
  const double A = thigh_m_, B = shank_m_;
  const double C2 = r.squaredNorm();

  double c_knee = (C2 - A * A - B * B) / (2.0 * A * B);
  // A straight leg aimed exactly at full reach rounds to |c| = 1 + 1e-16: not a clamp (1e-12 in
  // the cosine is ~1e-13 m of distance). The negated test also flags NaN.
  constexpr double kCosSlack = 1e-12;
  const bool reach_clamped = !(c_knee <= 1.0 + kCosSlack && c_knee >= -1.0 - kCosSlack);
  c_knee = std::clamp(c_knee, -1.0, 1.0);
  const double t_knee = std::acos(c_knee);
  const double b = -std::atan2(A * std::sin(t_knee), A * std::cos(t_knee) + B);

  // Keep the ankle roll in (-pi/2, pi/2]: u_z takes the sign of r_z.
  const double sgn = r.z() >= 0.0 ? 1.0 : -1.0;
  const double t_ankle_roll = std::atan2(sgn * r.y(), sgn * r.z());
  const double u_z = sgn * std::hypot(r.y(), r.z());
  const double t_ankle_pitch = b - std::atan2(r.x(), u_z);

  const Eigen::Matrix3d R_hip =
      R7 * Eigen::AngleAxisd(-t_ankle_roll, Eigen::Vector3d::UnitX()).toRotationMatrix() *
      Eigen::AngleAxisd(-(t_knee + t_ankle_pitch), Eigen::Vector3d::UnitY()).toRotationMatrix();
  const double t_yaw = std::atan2(-R_hip(0, 1), R_hip(1, 1));
  const double t_roll =
      std::atan2(R_hip(2, 1), -R_hip(0, 1) * std::sin(t_yaw) + R_hip(1, 1) * std::cos(t_yaw));
  const double t_pitch = std::atan2(-R_hip(2, 0), R_hip(2, 2));

  q << t_yaw, t_roll, t_pitch, t_knee, t_ankle_pitch, t_ankle_roll;
  q = q.cwiseProduct(sign_);  // URDF axis = sign * canonical axis
  return reach_clamped;
}

IkStatus LegIk::solve(const Eigen::Isometry3d& pelvis_T_sole, LegJoints& q_leg_rad) const {
  if (!pelvis_T_sole.matrix().allFinite()) {
    // Garbage in must not become NaN joint targets: hold a valid posture and say why.
    q_leg_rad = LegJoints::Zero().cwiseMax(lower_rad_).cwiseMin(upper_rad_);
    return IkStatus::kInvalidTarget;
  }
  const bool reach = analytic(pelvis_T_sole, q_leg_rad);
  bool limited = false;
  for (int i = 0; i < 6; ++i) {
    const double clamped = std::clamp(q_leg_rad[i], lower_rad_[i], upper_rad_[i]);
    limited = limited || clamped != q_leg_rad[i];
    q_leg_rad[i] = clamped;
  }
  if (limited) refine_within_limits(pelvis_T_sole, q_leg_rad);
  return static_cast<IkStatus>((reach ? 1u : 0u) | (limited ? 2u : 0u));
}

IkStatus LegIk::solve_into(const Eigen::Isometry3d& pelvis_T_sole,
                           Eigen::Ref<Eigen::VectorXd> q_rad) const {
  LegJoints q_leg;
  const IkStatus status = solve(pelvis_T_sole, q_leg);
  for (int i = 0; i < 6; ++i) q_rad[joint_idx_[i]] = q_leg[i];
  return status;
}

Eigen::Isometry3d LegIk::pelvis_T_ankle(const LegJoints& q) const {
  // Product of exponentials (each joint a rotation about its q = 0 axis, base coordinates).
  const Eigen::Vector3d* points[6] = {&pelvis_p_hip_,   &pelvis_p_hip_,    &pelvis_p_hip_,
                                      &pelvis_p_knee0_, &pelvis_p_ankle0_, &pelvis_p_ankle0_};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) T = T * screw(canonical_axis(i), *points[i], sign_[i] * q[i]);
  T.translation() += T.linear() * pelvis_p_ankle0_;
  return T;
}

Eigen::Isometry3d LegIk::pelvis_T_sole(const LegJoints& q_leg_rad) const {
  return pelvis_T_ankle(q_leg_rad) * ankle_T_sole_;
}

void LegIk::sole_jacobian(const LegJoints& q_leg_rad, LegJacobian& J) const {
  const Eigen::Vector3d* points[6] = {&pelvis_p_hip_,   &pelvis_p_hip_,    &pelvis_p_hip_,
                                      &pelvis_p_knee0_, &pelvis_p_ankle0_, &pelvis_p_ankle0_};
  const Eigen::Vector3d p_sole = pelvis_T_sole(q_leg_rad).translation();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d a = T.linear() * canonical_axis(i) * sign_[i];
    const Eigen::Vector3d o = T * (*points[i]);
    J.block<3, 1>(0, i) = a.cross(p_sole - o);
    J.block<3, 1>(3, i) = a;
    T = T * screw(canonical_axis(i), *points[i], sign_[i] * q_leg_rad[i]);
  }
}

bool LegIk::joint_velocities(const LegJoints& q_leg_rad, const Eigen::Matrix<double, 6, 1>& twist,
                             LegJoints& qdot_rad_s) const {
  LegJacobian J;
  sole_jacobian(q_leg_rad, J);
  Eigen::FullPivLU<LegJacobian> lu(J);
  lu.setThreshold(1e-6);
  if (!lu.isInvertible()) {
    qdot_rad_s.setZero();
    return false;
  }
  qdot_rad_s = lu.solve(twist);
  return true;
}

double LegIk::weighted_cost(const Eigen::Isometry3d& pelvis_T_sole_des, const LegJoints& q,
                            Eigen::Matrix<double, 6, 1>* err) const {
  const Eigen::Isometry3d T = pelvis_T_sole(q);
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = pelvis_T_sole_des.translation() - T.translation();
  e.tail<3>() = kOrientationWeight_m_rad * rotation_error(pelvis_T_sole_des.linear(), T.linear());
  if (err != nullptr) *err = e;
  return e.squaredNorm();
}

void LegIk::refine_within_limits(const Eigen::Isometry3d& pelvis_T_sole_des, LegJoints& q) const {
  // Levenberg-Marquardt with bound projection. Joints held at a bound by the descent direction are
  // frozen for the step, so the step uses the remaining freedom instead of pushing into a limit.
  constexpr int kMaxIterations = 60;
  double lambda = 1e-4;
  Eigen::Matrix<double, 6, 1> err;
  double cost = weighted_cost(pelvis_T_sole_des, q, &err);
  LegJacobian J;
  for (int it = 0; it < kMaxIterations && cost > 1e-26 && lambda < 1e8; ++it) {
    sole_jacobian(q, J);
    J.bottomRows<3>() *= kOrientationWeight_m_rad;
    LegJoints grad = J.transpose() * err;  // descent direction of the cost
    LegJacobian H = J.transpose() * J;
    for (int i = 0; i < 6; ++i) {
      const bool held =
          (q[i] <= lower_rad_[i] && grad[i] < 0.0) || (q[i] >= upper_rad_[i] && grad[i] > 0.0);
      if (held) {
        H.row(i).setZero();
        H.col(i).setZero();
        H(i, i) = 1.0;
        grad[i] = 0.0;
      }
    }
    H.diagonal().array() += lambda * (1.0 + H.diagonal().array());
    const LegJoints step = H.ldlt().solve(grad);
    LegJoints q_new = q + step;
    for (int i = 0; i < 6; ++i) q_new[i] = std::clamp(q_new[i], lower_rad_[i], upper_rad_[i]);
    Eigen::Matrix<double, 6, 1> err_new;
    const double cost_new = weighted_cost(pelvis_T_sole_des, q_new, &err_new);
    if (cost_new < cost) {
      const double gain = cost - cost_new;
      q = q_new;
      err = err_new;
      cost = cost_new;
      lambda = std::max(lambda * 0.3, 1e-12);
      if (gain < 1e-20 && step.norm() < 1e-12) break;
    } else {
      lambda *= 10.0;
    }
  }
}

}  // namespace stride::control
