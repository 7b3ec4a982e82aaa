#include "stride/control/whole_body_reference.hpp"

#include <algorithm>

namespace stride::control {

WholeBodyReference::WholeBodyReference(const RobotModel& model, const WholeBodyParams& params)
    : model_(model),
      params_(params),
      legs_{LegIk(model, LegSide::kLeft), LegIk(model, LegSide::kRight)} {
  const int n = model_.num_joints();
  sole_frame_[0] = model_.require_frame("l_sole");
  sole_frame_[1] = model_.require_frame("r_sole");
  g_.setZero(model_.num_dofs());
  J_.setZero(6, model_.num_dofs());
  J_com_.setZero(3, model_.num_dofs());
  nu_.setZero(model_.num_dofs());
  out_.q_rad.setZero(n);
  out_.dq_radps.setZero(n);
  out_.tau_ff_Nm.setZero(n);
  out_.ddq_radps2.setZero(n);
  dq_prev_.setZero(n);
  reset();
}

void WholeBodyReference::reset() {
  // q = 0 through a member (sized at construction): reset() runs in the cycle when walking
  // (re)starts, and Zero(n) would allocate a temporary.
  dq_prev_.setZero();
  model_.update(Eigen::Isometry3d::Identity(), dq_prev_);
  pelvis_p_com_ = model_.com_world();
  warm_ = false;
  have_prev_ = false;
  out_.ddq_radps2.setZero();
}

void WholeBodyReference::add_leg_inertia(int leg) {
  const auto& idx = legs_[leg].joint_indices();
  Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Zero();
  for (int k = 0; k < 6; ++k) {
    const int f = model_.joint_child_frame(idx[k]);
    const double m = model_.link_mass_kg(f);
    if (m <= 0.0) continue;
    model_.frame_jacobian(f, J_);
    const Eigen::Vector3d r = model_.world_T_frame(f).linear() * model_.link_com_local(f);
    Eigen::Matrix<double, 3, 6> Jc;
    for (int c = 0; c < 6; ++c) {
      const int col = 6 + idx[c];
      Jc.col(c) = J_.block<3, 1>(0, col) + J_.block<3, 1>(3, col).cross(r);
    }
    M.noalias() += m * Jc.transpose() * Jc;
  }
  Eigen::Matrix<double, 6, 1> qdd, tau;
  for (int k = 0; k < 6; ++k) {
    M(k, k) += params_.rotor_inertia_kgm2[k];
    qdd[k] = out_.ddq_radps2[idx[k]];
  }
  tau.noalias() = M * qdd;
  for (int k = 0; k < 6; ++k) out_.tau_ff_Nm[idx[k]] += tau[k];
}

void WholeBodyReference::leg_velocities(const WholeBodyTarget& t, const Eigen::Vector3d& v_pelvis) {
  const Eigen::Matrix3d& R = out_.world_T_pelvis.linear();
  const Eigen::Vector3d& p = out_.world_T_pelvis.translation();
  const Eigen::Vector3d& w = t.pelvis_angular_velocity_radps;
  for (int i = 0; i < 2; ++i) {
    const LegIk& leg = legs_[i];
    LegIk::LegJoints q_leg, qd_leg;
    for (int k = 0; k < 6; ++k) q_leg[k] = out_.q_rad[leg.joint_indices()[k]];
    const Eigen::Vector3d p_sole = t.world_T_sole[i].translation();
    Eigen::Matrix<double, 6, 1> twist;
    twist.head<3>() =
        R.transpose() * (t.sole_twist_world[i].head<3>() - v_pelvis - w.cross(p_sole - p));
    twist.tail<3>() = R.transpose() * (t.sole_twist_world[i].tail<3>() - w);
    out_.velocity_ok[i] = leg.joint_velocities(q_leg, twist, qd_leg);
    for (int k = 0; k < 6; ++k) out_.dq_radps[leg.joint_indices()[k]] = qd_leg[k];
  }
}

const WholeBodySolution& WholeBodyReference::solve(const WholeBodyTarget& t) {
  const int n = model_.num_joints();
  const Eigen::Matrix3d& R = t.world_R_pelvis;
  Eigen::Isometry3d world_T_pelvis = Eigen::Isometry3d::Identity();
  world_T_pelvis.linear() = R;
  world_T_pelvis.translation() = t.com_m - R * pelvis_p_com_;

  // CoM through the pelvis: fixed-point iteration on the pelvis position.
  const int iterations = std::max(params_.com_iterations, 1) + (warm_ ? 0 : 3);
  int it = 0;
  Eigen::Vector3d err = Eigen::Vector3d::Zero();
  for (;;) {
    const Eigen::Isometry3d pelvis_T_world = world_T_pelvis.inverse();
    for (int i = 0; i < 2; ++i) {
      out_.ik[i] = legs_[i].solve_into(pelvis_T_world * t.world_T_sole[i], out_.q_rad);
    }
    model_.update(world_T_pelvis, out_.q_rad);
    err = t.com_m - model_.com_world();
    ++it;
    if (err.norm() < params_.com_tolerance_m || it >= iterations) break;
    world_T_pelvis.translation() += err;
  }
  out_.iterations = it;
  out_.com_error_m = err.norm();
  out_.world_T_pelvis = world_T_pelvis;
  pelvis_p_com_ = R.transpose() * (model_.com_world() - world_T_pelvis.translation());
  warm_ = true;

  // Joint velocities: the pelvis velocity such that the CoM velocity is the desired one,
  // c_dot = v_p + w x (c - p) + J_com,q qdot(v_p), by fixed-point iteration (the legs' share of
  // the CoM motion is a fraction of the pelvis's, so it contracts quickly).
  model_.com_jacobian(J_com_);
  const Eigen::Vector3d w_x_r =
      t.pelvis_angular_velocity_radps.cross(model_.com_world() - world_T_pelvis.translation());
  Eigen::Vector3d v_pelvis = t.com_velocity_mps - w_x_r;
  for (int k = 0; k < 4; ++k) {
    leg_velocities(t, v_pelvis);
    const Eigen::Vector3d com_rate =
        v_pelvis + w_x_r + J_com_.topRows<3>().rightCols(n) * out_.dq_radps;
    v_pelvis += t.com_velocity_mps - com_rate;
  }
  leg_velocities(t, v_pelvis);
  out_.pelvis_velocity_mps = v_pelvis;

  // Desired joint accelerations by differences of the desired velocities, low-passed.
  if (have_prev_ && t.dt_s > 0.0) {
    const double a =
        params_.acceleration_cutoff_hz > 0.0
            ? t.dt_s / (t.dt_s + 1.0 / (6.283185307179586 * params_.acceleration_cutoff_hz))
            : 1.0;
    const double lim = params_.max_acceleration_radps2;
    for (int j = 0; j < n; ++j) {
      const double raw = std::clamp((out_.dq_radps[j] - dq_prev_[j]) / t.dt_s, -lim, lim);
      out_.ddq_radps2[j] += a * (raw - out_.ddq_radps2[j]);
    }
  }
  dq_prev_ = out_.dq_radps;
  have_prev_ = true;

  // Feed-forward: joint rows of g(q) - J_c^T f.
  model_.gravity_torques(g_);
  out_.tau_ff_Nm = g_.tail(n);
  for (int i = 0; i < 2; ++i) {
    const ContactForce& c = t.contact[i];
    if (!c.active) continue;
    model_.frame_jacobian(sole_frame_[i], J_);
    const Eigen::Vector3d p_sole = model_.world_T_frame(sole_frame_[i]).translation();
    Eigen::Matrix<double, 6, 1> wrench;
    wrench.head<3>() = c.force_world_N;
    wrench.tail<3>() = (c.cop_world_m - p_sole).cross(c.force_world_N);
    out_.tau_ff_Nm.noalias() -= J_.rightCols(n).transpose() * wrench;
  }
  if (t.dt_s > 0.0) {
    for (int i = 0; i < 2; ++i) {
      if (t.inertial_feed_forward[i]) add_leg_inertia(i);
    }
  }
  return out_;
}

}  // namespace stride::control
