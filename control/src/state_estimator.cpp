#include "stride/control/state_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace stride::control {
namespace {

Eigen::Matrix3d rot_z(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

FootWrenchEstimator make_wrench(const RobotModel& m, const StateEstimatorParams& p, int side) {
  // Fixed frames: their relative poses do not depend on q, the model at q = 0 gives them.
  RobotModel model = m;
  model.update(Eigen::Isometry3d::Identity(), Eigen::VectorXd::Zero(model.num_joints()));
  const int sole = model.require_frame(p.frames.sole[side]);
  const int sensor = model.require_frame(p.frames.ft_sensor[side]);
  const int foot = model.require_frame(p.frames.foot[side]);
  const Eigen::Isometry3d& w_sole = model.world_T_frame(sole);
  const Eigen::Isometry3d& w_sensor = model.world_T_frame(sensor);
  const Eigen::Isometry3d& w_foot = model.world_T_frame(foot);
  const Eigen::Vector3d sensor_p_com = w_sensor.inverse() * (w_foot * model.link_com_local(foot));
  return FootWrenchEstimator(p.contact, w_sole.inverse() * w_sensor, model.link_mass_kg(foot),
                             sensor_p_com);
}

}  // namespace

Pose2 EstimatedState::base_pose() const {
  return {world_T_pelvis.translation().x(), world_T_pelvis.translation().y(),
          heading_of(world_T_pelvis.linear())};
}

StateEstimator::StateEstimator(const RobotModel& model, const StateEstimatorParams& params)
    : model_(model),
      params_(params),
      gravity_mps2_(model.gravity().norm()),
      wrench_{make_wrench(model, params, 0), make_wrench(model, params, 1)} {
  imu_frame_ = model_.require_frame(params_.frames.imu);
  for (int i = 0; i < 2; ++i) {
    sole_frame_[i] = model_.require_frame(params_.frames.sole[i]);
    sensor_frame_[i] = model_.require_frame(params_.frames.ft_sensor[i]);
    J_sole_[i].setZero(6, model_.num_dofs());
  }
  J_com_.setZero(3, model_.num_dofs());
  model_.update(Eigen::Isometry3d::Identity(), Eigen::VectorXd::Zero(model_.num_joints()));
  pelvis_R_imu_ = model_.world_T_frame(imu_frame_).linear();
  s_.omega_radps = std::sqrt(gravity_mps2_ / params_.com_height_m);
}

void StateEstimator::reset(const Eigen::Vector2d& world_p_base_xy) {
  reset_xy_ = world_p_base_xy;
  initialised_ = false;
  s_ = EstimatedState{};
  s_.omega_radps = std::sqrt(gravity_mps2_ / params_.com_height_m);
  for (auto& w : wrench_) w.reset(false);
}

void StateEstimator::initialise(const std::array<Eigen::Isometry3d, 2>& pelvis_T_sole,
                                const Eigen::Matrix3d& world_R_pelvis_imu) {
  // The IMU's yaw is the truth at start (the robot boots facing +x of its world).
  s_.yaw_correction_rad = 0.0;
  yaw_rate_correction_ = 0.0;
  const Eigen::Matrix3d& R = world_R_pelvis_imu;
  const bool any = s_.feet[0].contact() || s_.feet[1].contact();
  double z_sum = 0.0;
  int n = 0;
  for (int i = 0; i < 2; ++i) {
    if (any && !s_.feet[i].contact()) continue;
    z_sum += (R * pelvis_T_sole[i].translation()).z();
    ++n;
  }
  // Base height such that the resting soles' mean height is 0.
  const double z = n > 0 ? -z_sum / n : 0.0;
  s_.world_T_pelvis.linear() = R;
  s_.world_T_pelvis.translation() = Eigen::Vector3d(reset_xy_.x(), reset_xy_.y(), z);
  for (int i = 0; i < 2; ++i) {
    FootEstimate& f = s_.feet[i];
    f.world_T_sole = s_.world_T_pelvis * pelvis_T_sole[i];
    f.anchor = {f.world_T_sole.translation().x(), f.world_T_sole.translation().y(),
                heading_of(f.world_T_sole.linear())};
    f.anchor_z_m = f.world_T_sole.translation().z();
    f.anchored = !any || f.contact();
    f.settled = f.anchored;
    f.contact_since_s = 0.0;
  }
  s_.pelvis_velocity_mps.setZero();
  s_.com_velocity_mps.setZero();
  initialised_ = true;
}

const EstimatedState& StateEstimator::update(const SensorInput& in) {
  const bool inputs_ok = in.joints_valid && in.imu.valid &&
                         in.q_rad.size() == model_.num_joints() &&
                         in.dq_radps.size() == model_.num_joints() && in.q_rad.allFinite() &&
                         in.dq_radps.allFinite() && in.imu.world_q_imu.coeffs().allFinite() &&
                         in.imu.gyro_imu_radps.allFinite();
  if (!inputs_ok) {
    s_.valid = false;
    return s_;
  }
  const double dt = initialised_ ? std::clamp(in.t_s - last_t_s_, 0.0, 0.1) : 0.0;
  last_t_s_ = in.t_s;
  s_.t_s = in.t_s;

  // Kinematics in the pelvis frame (base at the identity).
  model_.update(Eigen::Isometry3d::Identity(), in.q_rad);
  std::array<Eigen::Isometry3d, 2> pelvis_T_sole;
  for (int i = 0; i < 2; ++i) pelvis_T_sole[i] = model_.world_T_frame(sole_frame_[i]);

  const Eigen::Matrix3d world_R_imu = in.imu.world_q_imu.normalized().toRotationMatrix();
  const Eigen::Matrix3d world_R_pelvis_ahrs = world_R_imu * pelvis_R_imu_.transpose();
  const Eigen::Vector3d omega_pelvis = pelvis_R_imu_ * in.imu.gyro_imu_radps;  // pelvis frame

  // Attitude prediction: integrate the gyro (the AHRS's own estimate lags under the horizontal
  // accelerations of walking, which it mistakes for tilt).
  if (!initialised_) {
    attitude_ = Eigen::Quaterniond(world_R_pelvis_ahrs);
  } else {
    const double angle = omega_pelvis.norm() * dt;
    if (angle > 0.0) {
      attitude_ =
          attitude_ * Eigen::Quaterniond(Eigen::AngleAxisd(angle, omega_pelvis.normalized()));
    }
  }
  attitude_.normalize();

  // Foot wrenches: gravity's direction in each sensor frame needs only the tilt.
  const Eigen::Vector3d gravity = model_.gravity();
  const Eigen::Matrix3d world_R_pred = attitude_.toRotationMatrix();
  for (int i = 0; i < 2; ++i) {
    const Eigen::Matrix3d world_R_sensor =
        world_R_pred * model_.world_T_frame(sensor_frame_[i]).linear();
    s_.feet[i].wrench = wrench_[i].update(in.ft[i].force_N, in.ft[i].torque_Nm, in.ft[i].valid,
                                          world_R_sensor, gravity);
  }

  // Tilt correction toward a reference "up" seen from the pelvis: a loaded foot resting flat on
  // the (level) ground has its sole z axis vertical, which leg kinematics gives exactly; without
  // such a foot, the AHRS, slowly.
  if (initialised_ && dt > 0.0) {
    const double weight_N = model_.total_mass() * gravity_mps2_;
    Eigen::Vector3d up_ref = Eigen::Vector3d::Zero();
    double w_sum_flat = 0.0;
    for (int i = 0; i < 2; ++i) {
      const FootWrench& w = s_.feet[i].wrench;
      if (!w.contact || !w.cop_valid || w.fz_N < params_.flat_foot_min_share * weight_N) continue;
      const double hx = 0.5 * params_.foot_length_m - params_.flat_foot_cop_margin_m;
      const double hy = 0.5 * params_.foot_width_m - params_.flat_foot_cop_margin_m;
      if (std::abs(w.cop_sole_m.x()) > hx || std::abs(w.cop_sole_m.y()) > hy) continue;  // rolling
      up_ref += w.fz_N * pelvis_T_sole[i].linear().col(2);
      w_sum_flat += w.fz_N;
    }
    double tau = params_.kinematic_tilt_time_s;
    if (w_sum_flat > 0.0 && tau > 0.0) {
      up_ref /= w_sum_flat;
    } else {
      up_ref = world_R_pelvis_ahrs.transpose().col(2);
      tau = params_.ahrs_tilt_time_s;
    }
    if (tau > 0.0 && up_ref.norm() > 0.5) {
      up_ref.normalize();
      const Eigen::Vector3d up_pred = attitude_.toRotationMatrix().transpose().col(2);
      const Eigen::Vector3d axis = up_pred.cross(up_ref);
      const double sin_err = axis.norm();
      if (sin_err > 1e-12) {
        const double k = std::min(dt / tau, 1.0);
        const double angle = k * std::atan2(sin_err, up_pred.dot(up_ref));
        // Rotating the pelvis by -angle about `axis` (pelvis frame) turns up_pred toward up_ref.
        attitude_ = attitude_ * Eigen::Quaterniond(Eigen::AngleAxisd(-angle, axis / sin_err));
        attitude_.normalize();
      }
    }
  }
  const Eigen::Matrix3d world_R_pelvis_imu = attitude_.toRotationMatrix();

  if (!initialised_) initialise(pelvis_T_sole, world_R_pelvis_imu);

  // A foot that lost contact is no longer an anchor.
  for (int i = 0; i < 2; ++i) {
    if (!s_.feet[i].contact()) {
      s_.feet[i].anchored = false;
      s_.feet[i].settled = false;
    }
  }
  // An anchored foot that is still settling becomes a reference when it is the only one left.
  if (!(s_.feet[0].anchored && s_.feet[0].settled) &&
      !(s_.feet[1].anchored && s_.feet[1].settled)) {
    for (auto& f : s_.feet) f.settled = f.anchored;
  }

  // Weights of the settled anchors: by load, except that once a landing foot has settled it is
  // the only reference: the foot it takes over from is unloading and about to lift, and in
  // double support such a foot twists and slides on the ground (the two legs of a
  // position-controlled robot fight), which would drag the estimate.
  double w_sum = 0.0;
  const bool both =
      s_.feet[0].anchored && s_.feet[0].settled && s_.feet[1].anchored && s_.feet[1].settled;
  const int newer = s_.feet[0].contact_since_s > s_.feet[1].contact_since_s   ? 0
                    : s_.feet[1].contact_since_s > s_.feet[0].contact_since_s ? 1
                                                                              : -1;
  for (int i = 0; i < 2; ++i) {
    FootEstimate& f = s_.feet[i];
    f.weight = f.anchored && f.settled ? std::max(f.wrench.fz_N, 1e-3) : 0.0;
    if (both && newer >= 0 && i != newer && params_.prefer_newest_anchor) f.weight = 0.0;
    w_sum += f.weight;
  }
  Eigen::Matrix3d world_R_pelvis;
  Eigen::Vector3d world_p_pelvis;
  if (w_sum > 0.0) {
    for (auto& f : s_.feet) f.weight /= w_sum;
    // Yaw: circular weighted mean of the per-foot corrections.
    double sx = 0.0, sy = 0.0;
    for (int i = 0; i < 2; ++i) {
      const FootEstimate& f = s_.feet[i];
      if (f.weight <= 0.0) continue;
      const double yaw_kin = heading_of(world_R_pelvis_imu * pelvis_T_sole[i].linear());
      const double d = wrap_angle(f.anchor.yaw_rad - yaw_kin);
      sx += f.weight * std::cos(d);
      sy += f.weight * std::sin(d);
    }
    // The anchors say where yaw is in the long run; the gyro (integrated in the attitude) says
    // how it changes: a stance foot that twists on the ground while lightly loaded (the two feet
    // of a position-controlled robot fight in double support) would otherwise drag the yaw.
    // The gyro's yaw bias turns the anchors' correction into a ramp, which a proportional loop
    // follows with a lag of bias * tau; every new anchor would copy that lag and it would ratchet
    // up step by step. So the bias is learnt (the integral of a critically damped PI loop,
    // ki = kp^2 / 4) while the robot stands still on both feet, where the anchors are exact,
    // and held while it walks, where slipping feet would teach it noise.
    const double anchor_correction = std::atan2(sy, sx);
    const double tau = params_.yaw_anchor_time_s;
    if (tau > 0.0 && dt > 0.0) {
      const double e = wrap_angle(anchor_correction - s_.yaw_correction_rad);
      const double kp = 1.0 / tau;
      const double share = params_.flat_foot_min_share * model_.total_mass() * gravity_mps2_;
      const bool still = s_.feet[0].settled && s_.feet[1].settled &&
                         s_.feet[0].wrench.fz_N > share && s_.feet[1].wrench.fz_N > share &&
                         omega_pelvis.norm() < params_.still_rate_radps;
      if (still) yaw_rate_correction_ += 0.25 * kp * kp * e * dt;
      s_.yaw_correction_rad = wrap_angle(s_.yaw_correction_rad + std::min(kp * dt, 1.0) * e +
                                         yaw_rate_correction_ * dt);
    } else {
      s_.yaw_correction_rad = anchor_correction;
    }
    world_R_pelvis = rot_z(s_.yaw_correction_rad) * world_R_pelvis_imu;
    world_p_pelvis.setZero();
    for (int i = 0; i < 2; ++i) {
      const FootEstimate& f = s_.feet[i];
      if (f.weight <= 0.0) continue;
      const Eigen::Vector3d anchor_p(f.anchor.x_m, f.anchor.y_m, f.anchor_z_m);
      world_p_pelvis += f.weight * (anchor_p - world_R_pelvis * pelvis_T_sole[i].translation());
    }
  } else {
    // No anchor (both feet in the air): dead-reckon with the last velocity.
    world_R_pelvis = rot_z(s_.yaw_correction_rad) * world_R_pelvis_imu;
    world_p_pelvis = s_.world_T_pelvis.translation() + s_.pelvis_velocity_mps * dt;
  }
  s_.world_T_pelvis.linear() = world_R_pelvis;
  s_.world_T_pelvis.translation() = world_p_pelvis;

  // Feet: kinematics. A foot that touches down is anchored where it is; while another foot still
  // carries the robot, its anchor follows the kinematics until it has settled (loaded, or after
  // settle_time_s): a landing foot still rolls, bounces and turns for a few tens of milliseconds,
  // and freezing it at the first contact would freeze that error into the odometry.
  const double weight_N = model_.total_mass() * gravity_mps2_;
  for (int i = 0; i < 2; ++i) {
    FootEstimate& f = s_.feet[i];
    f.world_T_sole = s_.world_T_pelvis * pelvis_T_sole[i];
    const bool touchdown = f.contact() && !f.anchored;
    if (touchdown) {
      f.anchored = true;
      f.settled = false;
      f.contact_since_s = in.t_s;
    }
    if (f.anchored && !f.settled) {
      f.anchor = {f.world_T_sole.translation().x(), f.world_T_sole.translation().y(),
                  heading_of(f.world_T_sole.linear())};
      f.anchor_z_m = f.world_T_sole.translation().z();
      // The only foot on the ground is the reference at once.
      f.settled = w_sum <= 0.0 || f.wrench.fz_N >= params_.settle_load_share * weight_N ||
                  in.t_s - f.contact_since_s >= params_.settle_time_s;
    }
    const Eigen::Vector3d cop(f.wrench.cop_sole_m.x(), f.wrench.cop_sole_m.y(), 0.0);
    f.cop_world_m = (f.world_T_sole * cop).head<2>();
  }

  // Velocities. Gyro: IMU frame -> world.
  const Eigen::Vector3d omega = world_R_pelvis * omega_pelvis;
  s_.pelvis_angular_velocity_radps = omega;
  model_.com_jacobian(J_com_);
  const Eigen::Vector3d pelvis_com = model_.com_world();
  const Eigen::Vector3d world_com = s_.world_T_pelvis * pelvis_com;
  const Eigen::Vector3d com_rate_joints =
      world_R_pelvis * (J_com_.topRows<3>().rightCols(model_.num_joints()) * in.dq_radps);
  if (w_sum > 0.0) {
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (int i = 0; i < 2; ++i) {
      const FootEstimate& f = s_.feet[i];
      if (f.weight <= 0.0) continue;
      model_.frame_jacobian(sole_frame_[i], J_sole_[i]);
      const Eigen::Vector3d sole_rate_joints =
          world_R_pelvis * (J_sole_[i].topRows<3>().rightCols(model_.num_joints()) * in.dq_radps);
      const Eigen::Vector3d r = f.world_T_sole.translation() - world_p_pelvis;
      v += f.weight * (-omega.cross(r) - sole_rate_joints);
    }
    s_.pelvis_velocity_mps = v;
  }
  const Eigen::Vector3d com_vel_raw =
      s_.pelvis_velocity_mps + omega.cross(world_com - world_p_pelvis) + com_rate_joints;
  const double fc = params_.com_velocity_cutoff_hz;
  if (fc > 0.0 && dt > 0.0) {
    const double a = dt / (dt + 1.0 / (2.0 * std::numbers::pi * fc));
    s_.com_velocity_mps += a * (com_vel_raw - s_.com_velocity_mps);
  } else {
    s_.com_velocity_mps = com_vel_raw;
  }
  s_.com_m = world_com;
  s_.dcm_m = world_com.head<2>() + s_.com_velocity_mps.head<2>() / s_.omega_radps;

  // Net ZMP over the feet whose CoP is meaningful.
  double fz = 0.0;
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (const FootEstimate& f : s_.feet) {
    if (!f.wrench.cop_valid) continue;
    fz += f.wrench.fz_N;
    m += f.wrench.fz_N * f.cop_world_m;
  }
  s_.total_fz_N = fz;
  s_.zmp_valid = fz > 0.0;
  s_.zmp_m = s_.zmp_valid ? Eigen::Vector2d(m / fz) : Eigen::Vector2d(world_com.head<2>());
  s_.tilt_rad = std::acos(std::clamp(world_R_pelvis(2, 2), -1.0, 1.0));
  s_.valid = true;
  return s_;
}

}  // namespace stride::control
