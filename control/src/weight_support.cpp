// Weight support at a measured posture: see weight_support.hpp for the statics and the citations.
#include "stride/control/weight_support.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "stride/control/footstep.hpp"

namespace stride::control {

WeightSupport::WeightSupport(const RobotModel& model,
                             const std::array<std::string_view, 2>& sole_frames,
                             std::string_view imu_frame, const WeightSupportParams& params)
    : model_(model), params_(params) {
  if (!(params_.foot_length_m > 0.0) || !(params_.foot_width_m > 0.0)) {
    throw std::invalid_argument("weight support: foot_length_m and foot_width_m must be > 0");
  }
  if (!(params_.contact_min_N >= 0.0)) {
    throw std::invalid_argument("weight support: contact_min_N must be >= 0");
  }
  if (!(params_.contact_touch_N >= 0.0 && params_.contact_touch_N <= params_.contact_min_N)) {
    throw std::invalid_argument("weight support: contact_touch_N must be in [0, contact_min_N]");
  }
  if (!(params_.contact_height_tol_m > 0.0)) {
    throw std::invalid_argument("weight support: contact_height_tol_m must be > 0");
  }
  if (!(params_.com_velocity_gain >= 0.0 && params_.com_velocity_gain <= 2.0)) {
    throw std::invalid_argument("weight support: com_velocity_gain must be in [0, 2]");
  }
  if (!(params_.friction_coefficient > 0.0)) {
    throw std::invalid_argument("weight support: friction_coefficient must be > 0");
  }
  for (int i = 0; i < 2; ++i) sole_[i] = model_.require_frame(sole_frames[i]);
  imu_ = model_.require_frame(imu_frame);
  const int n = model_.num_joints();
  // A joint is in a leg when the link it moves is the sole's or one of its ancestors.
  for (int i = 0; i < 2; ++i) {
    for (int f = sole_[i]; f > 0; f = model_.parent_frame(f)) {
      for (int j = 0; j < n; ++j) {
        if (model_.joint_child_frame(j) == f) leg_[i] |= joint_bit(j);
      }
    }
    J_sole_[i].setZero(6, model_.num_dofs());
  }
  g_.setZero(model_.num_dofs());
  J_.setZero(6, model_.num_dofs());
  J_com_.setZero(3, model_.num_dofs());
  nu_.setZero(model_.num_dofs());
  q_fit_.setZero(n);
  // The IMU sits on the pelvis (a fixed mount): its attitude relative to the pelvis does not
  // depend on the legs, so the zero posture gives it.
  model_.update(Eigen::Isometry3d::Identity(), Eigen::VectorXd::Zero(n));
  pelvis_R_imu_ = model_.world_T_frame(imu_).linear();
}

bool WeightSupport::attitude_ok(const Eigen::Quaterniond& world_q_imu) {
  return world_q_imu.coeffs().allFinite() && world_q_imu.norm() > 0.5;
}

Eigen::Isometry3d WeightSupport::pelvis_at(const Eigen::Quaterniond& world_q_imu) const {
  Eigen::Isometry3d world_T_pelvis = Eigen::Isometry3d::Identity();
  world_T_pelvis.linear() = world_q_imu.normalized().toRotationMatrix() * pelvis_R_imu_.transpose();
  return world_T_pelvis;
}

namespace {

SoleContacts contacts_above(const std::array<double, 2>& fz_N, double min_N) {
  SoleContacts c;
  for (int i = 0; i < 2; ++i) c.loaded[i] = std::isfinite(fz_N[i]) && fz_N[i] > min_N;
  c.still = c.loaded[0] && (!c.loaded[1] || fz_N[0] >= fz_N[1]) ? 0 : 1;
  return c;
}

}  // namespace

SoleContacts WeightSupport::contacts_from_loads(const std::array<double, 2>& fz_N) const {
  return contacts_above(fz_N, params_.contact_min_N);
}

SoleContacts WeightSupport::contacts_touching(const std::array<double, 2>& fz_N) const {
  return contacts_above(fz_N, params_.contact_touch_N);
}

SoleContacts WeightSupport::contacts_from_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q_rad,
                                                     const Eigen::Quaterniond& world_q_imu) {
  SoleContacts c;
  if (q_rad.size() != model_.num_joints() || !q_rad.allFinite() || !attitude_ok(world_q_imu)) {
    return c;
  }
  model_.update(pelvis_at(world_q_imu), q_rad);
  const double z_l = model_.world_T_frame(sole_[0]).translation().z();
  const double z_r = model_.world_T_frame(sole_[1]).translation().z();
  const double lowest = std::min(z_l, z_r);
  c.loaded[0] = z_l - lowest <= params_.contact_height_tol_m;
  c.loaded[1] = z_r - lowest <= params_.contact_height_tol_m;
  c.still = z_l <= z_r ? 0 : 1;
  return c;
}

Eigen::Quaterniond WeightSupport::attitude_with_sole_level(
    const Eigen::Ref<const Eigen::VectorXd>& q_rad, int side) {
  if (q_rad.size() != model_.num_joints() || !q_rad.allFinite() || side < 0 || side > 1) {
    return Eigen::Quaterniond::Identity();
  }
  model_.update(Eigen::Isometry3d::Identity(), q_rad);
  // world_R_sole = I: world_R_imu = (pelvis_R_sole)^T pelvis_R_imu.
  const Eigen::Matrix3d pelvis_R_sole = model_.world_T_frame(sole_[side]).linear();
  return Eigen::Quaterniond(pelvis_R_sole.transpose() * pelvis_R_imu_).normalized();
}

const WeightSupportResult& WeightSupport::compute(const Eigen::Ref<const Eigen::VectorXd>& q_rad,
                                                  const Eigen::Ref<const Eigen::VectorXd>& dq_radps,
                                                  const Eigen::Quaterniond& world_q_imu,
                                                  const std::array<double, 2>& fz_N,
                                                  Eigen::Ref<Eigen::VectorXd> tau_Nm) {
  if (!std::isfinite(fz_N[0]) || !std::isfinite(fz_N[1])) {
    out_ = WeightSupportResult{};
    tau_Nm.setZero();
    return out_;
  }
  return compute_with_contacts(q_rad, dq_radps, world_q_imu, contacts_from_loads(fz_N),
                               Eigen::Vector2d::Zero(), tau_Nm);
}

const WeightSupportResult& WeightSupport::compute_with_contacts(
    const Eigen::Ref<const Eigen::VectorXd>& q_rad,
    const Eigen::Ref<const Eigen::VectorXd>& dq_radps, const Eigen::Quaterniond& world_q_imu,
    const SoleContacts& contacts, const Eigen::Vector2d& com_offset_heading_m,
    Eigen::Ref<Eigen::VectorXd> tau_Nm, JointSet lost) {
  out_ = WeightSupportResult{};
  tau_Nm.setZero();
  const int n = model_.num_joints();
  if (q_rad.size() != n || dq_radps.size() != n || tau_Nm.size() != n || !q_rad.allFinite() ||
      !dq_radps.allFinite() || !attitude_ok(world_q_imu) || !com_offset_heading_m.allFinite()) {
    return out_;
  }
  const Eigen::Isometry3d world_T_pelvis = pelvis_at(world_q_imu);
  model_.update(world_T_pelvis, q_rad);
  model_.gravity_torques(g_);
  tau_Nm = g_.tail(n);
  out_.com_world_m = model_.com_world();

  const std::array<bool, 2>& loaded = contacts.loaded;
  for (int i = 0; i < 2; ++i) {
    if (loaded[i]) ++out_.loaded_feet;
  }
  out_.ok = true;
  if (out_.loaded_feet == 0) return out_;  // airborne: each leg holds its own links

  // The CoM velocity with a loaded sole still: its twist J_b nu_b + J_q dq = 0 gives the base's
  // twist nu_b (J_b, the base columns, is invertible: [I -[r]x; 0 I]).
  // A lost joint's velocity may be unknown: the leg without one is held still where it can be.
  int preferred = contacts.still == 1 ? 1 : 0;
  if ((lost & leg_[preferred]) != 0 && loaded[1 - preferred] && (lost & leg_[1 - preferred]) == 0) {
    preferred = 1 - preferred;
  }
  const int still = loaded[preferred] ? preferred : 1 - preferred;
  model_.frame_jacobian(sole_[still], J_);
  const Eigen::Matrix<double, 6, 6> J_base = J_.leftCols<6>();
  Eigen::Matrix<double, 6, 1> joint_twist;
  joint_twist.noalias() = J_.rightCols(n) * dq_radps;
  nu_.head<6>() = -J_base.partialPivLu().solve(joint_twist);
  nu_.tail(n) = dq_radps;
  model_.com_jacobian(J_com_);
  out_.com_velocity_mps.noalias() = J_com_ * nu_;
  const double height_m =
      std::max(out_.com_world_m.z() - model_.world_T_frame(sole_[still]).translation().z(), 0.1);
  const double omega = std::sqrt(model_.gravity().norm() / height_m);

  const Eigen::Vector3d weight_N = -model_.total_mass() * model_.gravity();
  // The shares come from where the CoM lies between the soles (the statics' own answer), not from
  // the measured loads: following those would feed a lean back into the torques that caused it.
  std::array<double, 2> share{};
  // The model's CoM error turns with the pelvis' heading.
  const Eigen::Vector2d com_offset =
      Eigen::Rotation2Dd(heading_of(world_T_pelvis.linear())) * com_offset_heading_m;
  const Eigen::Vector2d c = out_.com_world_m.head<2>() + com_offset +
                            params_.com_velocity_gain / omega * out_.com_velocity_mps.head<2>();
  const Eigen::Vector2d p_l = model_.world_T_frame(sole_[0]).translation().head<2>();
  const Eigen::Vector2d p_r = model_.world_T_frame(sole_[1]).translation().head<2>();
  if (out_.loaded_feet == 2) {
    const Eigen::Vector2d d = p_l - p_r;
    const double d2 = d.squaredNorm();
    share[0] = d2 > 1e-6 ? std::clamp((c - p_r).dot(d) / d2, 0.0, 1.0) : 0.5;
    share[1] = 1.0 - share[0];
  } else {
    share[loaded[0] ? 0 : 1] = 1.0;
  }
  const Eigen::Vector2d mean = share[0] * p_l + share[1] * p_r;
  const Eigen::Vector2d offset = c - mean;
  std::array<Eigen::Matrix<double, 6, 1>, 2> wrench{};
  for (int i = 0; i < 2; ++i) {
    if (!loaded[i]) continue;
    const Eigen::Isometry3d& world_T_sole = model_.world_T_frame(sole_[i]);
    const Eigen::Vector3d p_sole = world_T_sole.translation();
    // The offset in the sole's own axes, clamped into its rectangle.
    Eigen::Vector3d d =
        world_T_sole.linear().transpose() * Eigen::Vector3d(offset.x(), offset.y(), 0.0);
    const Eigen::Vector2d wanted = d.head<2>();
    d.x() = std::clamp(d.x(), -0.5 * params_.foot_length_m, 0.5 * params_.foot_length_m);
    d.y() = std::clamp(d.y(), -0.5 * params_.foot_width_m, 0.5 * params_.foot_width_m);
    d.z() = 0.0;
    out_.cop_clamp_m = std::max(out_.cop_clamp_m, (wanted - d.head<2>()).norm());
    const Eigen::Vector3d cop = p_sole + world_T_sole.linear() * d;
    const Eigen::Vector3d f = share[i] * weight_N;
    wrench[i].head<3>() = f;
    wrench[i].tail<3>() = (cop - p_sole).cross(f);
    model_.frame_jacobian(sole_[i], J_sole_[i]);
  }
  // Lost joints matter where a loaded leg holds them and the other foot can take the difference.
  const JointSet held = lost & ((loaded[0] ? leg_[0] : 0) | (loaded[1] ? leg_[1] : 0));
  if (held != 0 && out_.loaded_feet == 2) out_.redistribution = redistribute(held, wrench);
  for (int i = 0; i < 2; ++i) {
    if (loaded[i]) tau_Nm.noalias() -= J_sole_[i].rightCols(n).transpose() * wrench[i];
  }
  for (int j = 0; j < n; ++j) {
    if (lost & joint_bit(j))
      out_.lost_torque_Nm = std::max(out_.lost_torque_Nm, std::abs(tau_Nm[j]));
  }
  return out_;
}

double WeightSupport::redistribute(JointSet lost,
                                   std::array<Eigen::Matrix<double, 6, 1>, 2>& wrench) {
  using Vec12 = Eigen::Matrix<double, 12, 1>;
  using Mat12 = Eigen::Matrix<double, 12, 12>;
  const int n = model_.num_joints();
  // Cost of a unit change per foot [f; m] (N, N m): a moment through a 0.1 m lever costs as much
  // as a load change, horizontal forces (friction) four times as much. Load shifts 25 times as
  // dear were measured and not kept: better for a knee limp mid-stride, worse at other phases
  // (the worst of 20 walking cases 1.23 m/s against 1.16). The constraints are penalties far
  // stiffer than these costs; the total wrench's the stiffest, so that it is kept when both cannot
  // hold.
  constexpr double kMomentCost = 100.0;
  constexpr double kHorizontalCost = 4.0;
  constexpr double kLoadCost = 1.0;
  constexpr double kBalanceWeight = 1e8;
  constexpr double kLostWeight = 1e6;
  Vec12 cost;
  for (int i = 0; i < 2; ++i) {
    cost.segment<6>(6 * i) << kHorizontalCost, kHorizontalCost, kLoadCost, kMomentCost, kMomentCost,
        kMomentCost;
  }
  Mat12 normal = cost.asDiagonal();
  Vec12 rhs = Vec12::Zero();
  // The total wrench on the base is kept: sum_i J_i,base^T dw_i = 0.
  Eigen::Matrix<double, 6, 12> balance;
  for (int i = 0; i < 2; ++i) balance.middleCols<6>(6 * i) = J_sole_[i].leftCols<6>().transpose();
  normal.noalias() += kBalanceWeight * balance.transpose() * balance;
  for (int j = 0; j < n; ++j) {
    if ((lost & joint_bit(j)) == 0) continue;
    // tau_j = g_j - sum_i J_i,j^T w_i; zero after the change: row . dw = tau_j.
    Vec12 row;
    double tau_j = g_[6 + j];
    for (int i = 0; i < 2; ++i) {
      row.segment<6>(6 * i) = J_sole_[i].col(6 + j);
      tau_j -= J_sole_[i].col(6 + j).dot(wrench[i]);
    }
    normal.noalias() += kLostWeight * row * row.transpose();
    rhs += kLostWeight * tau_j * row;
  }
  const Vec12 dw = normal.ldlt().solve(rhs);
  if (!dw.allFinite()) return 0.0;
  // As far as the contacts allow: every condition is linear in the share a (load a fz >= 0 and
  // |m| <= k fz), so the largest a in [0, 1] comes from the first one to bind. Friction is the
  // square pyramid inside the cone.
  double a = 1.0;
  const double mu = params_.friction_coefficient / std::sqrt(2.0);
  const double hl = 0.5 * params_.foot_length_m;
  const double hw = 0.5 * params_.foot_width_m;
  auto bound = [&a](double c0, double c1) {  // c0 + a c1 >= 0
    if (c1 < 0.0) a = std::min(a, std::max(c0, 0.0) / -c1);
  };
  for (int i = 0; i < 2; ++i) {
    const Eigen::Matrix3d R = model_.world_T_frame(sole_[i]).linear();
    const Eigen::Vector3d f0 = R.transpose() * wrench[i].head<3>();
    const Eigen::Vector3d m0 = R.transpose() * wrench[i].tail<3>();
    const Eigen::Vector3d f1 = R.transpose() * dw.segment<3>(6 * i);
    const Eigen::Vector3d m1 = R.transpose() * dw.segment<3>(6 * i + 3);
    bound(f0.z(), f1.z());
    for (const double s : {-1.0, 1.0}) {
      bound(hl * f0.z() + s * m0.y(), hl * f1.z() + s * m1.y());  // CoP x = -m_y / f_z
      bound(hw * f0.z() + s * m0.x(), hw * f1.z() + s * m1.x());  // CoP y = m_x / f_z
      bound(mu * f0.z() + s * f0.x(), mu * f1.z() + s * f1.x());
      bound(mu * f0.z() + s * f0.y(), mu * f1.z() + s * f1.y());
    }
  }
  for (int i = 0; i < 2; ++i) wrench[i] += a * dw.segment<6>(6 * i);
  return a;
}

Eigen::Isometry3d WeightSupport::left_T_right_sole(const Eigen::Ref<const Eigen::VectorXd>& q_rad) {
  if (q_rad.size() != model_.num_joints() || !q_rad.allFinite())
    return Eigen::Isometry3d::Identity();
  model_.update(Eigen::Isometry3d::Identity(), q_rad);
  return model_.world_T_frame(sole_[0]).inverse() * model_.world_T_frame(sole_[1]);
}

int WeightSupport::leg_of(JointSet joints) const {
  const bool in_left = (joints & leg_[0]) != 0;
  const bool in_right = (joints & leg_[1]) != 0;
  return in_left == in_right ? -1 : (in_left ? 0 : 1);
}

bool WeightSupport::fit_unknown_by_closure(Eigen::Ref<Eigen::VectorXd> q_rad,
                                           const Eigen::Isometry3d& left_T_right,
                                           JointSet unknown) {
  const int n = model_.num_joints();
  const int fitted = leg_of(unknown);
  if (q_rad.size() != n || !q_rad.allFinite() || !left_T_right.matrix().allFinite() || fitted < 0) {
    return false;
  }
  const JointSet fit = unknown & leg_[fitted];
  const Eigen::Isometry3d held_T_fitted = fitted == 0 ? left_T_right.inverse() : left_T_right;
  q_fit_ = q_rad;
  constexpr int kIterations = 6;
  constexpr double kRegularization = 1e-8;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  for (int it = 0; it < kIterations; ++it) {
    // The pelvis as the world: the held sole's pose follows from its measured leg.
    model_.update(Eigen::Isometry3d::Identity(), q_fit_);
    const Eigen::Isometry3d target = model_.world_T_frame(sole_[1 - fitted]) * held_T_fitted;
    const Eigen::Isometry3d& now = model_.world_T_frame(sole_[fitted]);
    const Eigen::AngleAxisd turn(target.linear() * now.linear().transpose());
    Vec6 e;
    e.head<3>() = target.translation() - now.translation();
    e.tail<3>() = turn.angle() * turn.axis();
    if (e.norm() < 1e-10) break;
    model_.frame_jacobian(sole_[fitted], J_sole_[fitted]);
    // Least change of the fitted joints: dq = C^T (C C^T + r I)^-1 e, C their Jacobian columns.
    Mat6 cct = kRegularization * Mat6::Identity();
    for (int j = 0; j < n; ++j) {
      if (fit & joint_bit(j)) {
        const Vec6 col = J_sole_[fitted].col(6 + j);
        cct.noalias() += col * col.transpose();
      }
    }
    const Vec6 y = cct.ldlt().solve(e);
    for (int j = 0; j < n; ++j) {
      if (fit & joint_bit(j)) q_fit_[j] += J_sole_[fitted].col(6 + j).dot(y);
    }
  }
  if (!q_fit_.allFinite()) return false;
  q_rad = q_fit_;
  return true;
}

bool WeightSupport::fit_unknown_by_ground(Eigen::Ref<Eigen::VectorXd> q_rad, JointSet unknown) {
  const int n = model_.num_joints();
  const int fitted = leg_of(unknown);
  if (q_rad.size() != n || !q_rad.allFinite() || fitted < 0) return false;
  const JointSet fit = unknown & leg_[fitted];
  q_fit_ = q_rad;
  constexpr int kIterations = 8;
  constexpr double kRegularization = 1e-8;
  // Flat on the same ground: within a few millimetres and degrees, as measured soles lie.
  constexpr double kHeightTol_m = 0.005;
  constexpr double kTiltTol_rad = 0.05;
  using Mat3 = Eigen::Matrix3d;
  using Vec3 = Eigen::Vector3d;
  Vec3 r = Vec3::Zero();
  for (int it = 0; it <= kIterations; ++it) {
    model_.update(Eigen::Isometry3d::Identity(), q_fit_);
    const Eigen::Isometry3d& held = model_.world_T_frame(sole_[1 - fitted]);
    const Eigen::Isometry3d& now = model_.world_T_frame(sole_[fitted]);
    const Vec3 x = held.linear().col(0), y = held.linear().col(1), z = held.linear().col(2);
    // Height above the held sole's plane; tilt (z x z_fitted) along the plane's axes: their
    // changes are z^T v, x^T w, y^T w for the sole's velocity v and rate w, near coplanar.
    const Vec3 tilt = z.cross(now.linear().col(2));
    r = Vec3(z.dot(now.translation() - held.translation()), x.dot(tilt), y.dot(tilt));
    if (it == kIterations || r.norm() < 1e-10) break;
    model_.frame_jacobian(sole_[fitted], J_sole_[fitted]);
    // Joint j's column of r's Jacobian.
    const auto column = [&](int j) {
      const auto col = J_sole_[fitted].col(6 + j);
      return Vec3(z.dot(col.head<3>()), x.dot(col.tail<3>()), y.dot(col.tail<3>()));
    };
    // Least change of the fitted joints, as in fit_unknown_by_closure().
    Mat3 cct = kRegularization * Mat3::Identity();
    for (int j = 0; j < n; ++j) {
      if (fit & joint_bit(j)) cct.noalias() += column(j) * column(j).transpose();
    }
    const Vec3 k = cct.ldlt().solve(-r);
    for (int j = 0; j < n; ++j) {
      if (fit & joint_bit(j)) q_fit_[j] += column(j).dot(k);
    }
  }
  if (!q_fit_.allFinite() || std::abs(r[0]) > kHeightTol_m ||
      std::hypot(r[1], r[2]) > kTiltTol_rad) {
    return false;
  }
  q_rad = q_fit_;
  return true;
}

}  // namespace stride::control
