#include "stride/sim/sim_sensors.hpp"

#include <cmath>

namespace stride::sim {
namespace {

Eigen::Matrix3d body_rotation(const mjData* d, int body) {
  // xmat is row-major.
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = d->xmat[9 * body + 3 * i + j];
  return r;
}

}  // namespace

Eigen::Vector3d body_angular_velocity_local(const mjModel* m, const mjData* d, int body) {
  mjtNum res[6];
  mj_objectVelocity(m, d, mjOBJ_BODY, body, res, 1);
  return {res[0], res[1], res[2]};
}

Eigen::Vector3d body_specific_force_local(const mjModel* m, const mjData* d, int body) {
  // cacc carries the gravity offset (the world "accelerates" at −g in the RNE), so the linear
  // part is the specific force an accelerometer measures; mj_objectAcceleration also adds the
  // ω × v term that turns the spatial acceleration into the point's classical one.
  mjtNum res[6];
  mj_objectAcceleration(m, d, mjOBJ_BODY, body, res, 1);
  return {res[3], res[4], res[5]};
}

SimImu::SimImu(const ImuSimParams& params, Rng rng, double gravity_mps2)
    : p_(params), rng_(rng), g_(gravity_mps2) {}

void SimImu::reset(const Eigen::Quaterniond& world_q_imu) {
  q_ = world_q_imu.normalized();
  integral_.setZero();
}

void SimImu::update(const Eigen::Vector3d& gyro_true_radps, const Eigen::Vector3d& accel_true_mps2,
                    double dt_s) {
  const Eigen::Vector3d gyro_bias(p_.gyro_bias_radps[0], p_.gyro_bias_radps[1],
                                  p_.gyro_bias_radps[2]);
  const Eigen::Vector3d accel_bias(p_.accel_bias_mps2[0], p_.accel_bias_mps2[1],
                                   p_.accel_bias_mps2[2]);
  Eigen::Vector3d gyro = gyro_true_radps + gyro_bias;
  Eigen::Vector3d accel = accel_true_mps2 + accel_bias;
  for (int k = 0; k < 3; ++k) {
    gyro[k] += rng_.gaussian(p_.gyro_noise_radps);
    accel[k] += rng_.gaussian(p_.accel_noise_mps2);
  }

  // Gravity correction only when the accelerometer is mostly measuring gravity.
  Eigen::Vector3d omega = gyro;
  const double a_norm = accel.norm();
  if (a_norm > 1e-6 && std::abs(a_norm - g_) < p_.ahrs_accel_gate_mps2) {
    const Eigen::Vector3d up_measured = accel / a_norm;
    const Eigen::Vector3d up_estimated = q_.conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d err = up_measured.cross(up_estimated);
    if (p_.ahrs_ki_per_s2 > 0.0) integral_ += p_.ahrs_ki_per_s2 * err * dt_s;
    omega += p_.ahrs_kp_per_s * err + integral_;
  }
  // q ← q ⊗ exp(ω dt / 2), body-frame rate.
  const double angle = omega.norm() * dt_s;
  if (angle > 0.0) {
    q_ = (q_ * Eigen::Quaterniond(Eigen::AngleAxisd(angle, omega.normalized()))).normalized();
  }

  sample_.world_q_imu_wxyz = {q_.w(), q_.x(), q_.y(), q_.z()};
  for (int k = 0; k < 3; ++k) {
    sample_.gyro_radps[k] = gyro[k];
    sample_.accel_mps2[k] = accel[k];
  }
}

SimFt::SimFt(const FtSimParams& params, Rng rng, int foot_body, int sensor_body)
    : p_(params), rng_(rng), foot_(foot_body), sensor_(sensor_body) {}

hal::FtSample SimFt::true_wrench(const mjModel* m, const mjData* d) const {
  // cfrc_int = [torque; force] the parent exerts on the foot's subtree, about the subtree CoM of
  // the tree's root, world axes. The foot pushes on the ankle with the opposite wrench.
  const mjtNum* w = d->cfrc_int + 6 * foot_;
  const Eigen::Vector3d torque_c(-w[0], -w[1], -w[2]);
  const Eigen::Vector3d force(-w[3], -w[4], -w[5]);
  const mjtNum* c_ptr = d->subtree_com + 3 * m->body_rootid[foot_];
  const Eigen::Vector3d c(c_ptr[0], c_ptr[1], c_ptr[2]);
  const Eigen::Vector3d p(d->xpos[3 * sensor_], d->xpos[3 * sensor_ + 1], d->xpos[3 * sensor_ + 2]);
  const Eigen::Vector3d torque_p = torque_c + (c - p).cross(force);
  const Eigen::Matrix3d world_r_sensor = body_rotation(d, sensor_);
  const Eigen::Vector3d f_s = world_r_sensor.transpose() * force;
  const Eigen::Vector3d t_s = world_r_sensor.transpose() * torque_p;
  hal::FtSample s;
  for (int k = 0; k < 3; ++k) {
    s.force_N[k] = f_s[k];
    s.torque_Nm[k] = t_s[k];
  }
  return s;
}

const hal::FtSample& SimFt::measure(const mjModel* m, const mjData* d) {
  sample_ = true_wrench(m, d);
  for (int k = 0; k < 3; ++k) {
    sample_.force_N[k] += p_.force_bias_N[k] + rng_.gaussian(p_.force_noise_N);
    sample_.torque_Nm[k] += p_.torque_bias_Nm[k] + rng_.gaussian(p_.torque_noise_Nm);
  }
  return sample_;
}

}  // namespace stride::sim
