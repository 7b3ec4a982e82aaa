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
  if (!(params_.contact_height_tol_m > 0.0)) {
    throw std::invalid_argument("weight support: contact_height_tol_m must be > 0");
  }
  if (!(params_.com_velocity_gain >= 0.0 && params_.com_velocity_gain <= 2.0)) {
    throw std::invalid_argument("weight support: com_velocity_gain must be in [0, 2]");
  }
  for (int i = 0; i < 2; ++i) sole_[i] = model_.require_frame(sole_frames[i]);
  imu_ = model_.require_frame(imu_frame);
  const int n = model_.num_joints();
  g_.setZero(model_.num_dofs());
  J_.setZero(6, model_.num_dofs());
  J_com_.setZero(3, model_.num_dofs());
  nu_.setZero(model_.num_dofs());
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

SoleContacts WeightSupport::contacts_from_loads(const std::array<double, 2>& fz_N) const {
  SoleContacts c;
  for (int i = 0; i < 2; ++i)
    c.loaded[i] = std::isfinite(fz_N[i]) && fz_N[i] > params_.contact_min_N;
  c.still = c.loaded[0] && (!c.loaded[1] || fz_N[0] >= fz_N[1]) ? 0 : 1;
  return c;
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
    Eigen::Ref<Eigen::VectorXd> tau_Nm) {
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
  const int preferred = contacts.still == 1 ? 1 : 0;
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
    Eigen::Matrix<double, 6, 1> wrench;
    wrench.head<3>() = f;
    wrench.tail<3>() = (cop - p_sole).cross(f);
    model_.frame_jacobian(sole_[i], J_);
    tau_Nm.noalias() -= J_.rightCols(n).transpose() * wrench;
  }
  return out_;
}

}  // namespace stride::control
