// Simulated IMU and foot force/torque sensors, computed from MuJoCo's state.
//
// IMU (on `imu_link`): angular rate and specific force in the IMU frame, plus the orientation of an
// AHRS that has no magnetometer. The AHRS is a Mahony-style complementary filter
// (R. Mahony, T. Hamel, J.-M. Pflimlin, "Nonlinear Complementary Filters on the Special Orthogonal
// Group", IEEE TAC 53(5), 2008, eq. 32–33 in the explicit form): it integrates its own (noisy,
// biased) gyro and pulls the estimated "up" direction towards the measured specific force.
// That correction is a rotation about a horizontal axis, so roll and pitch are observed while yaw
// is purely integrated: it drifts with the gyro bias and never sees the robot being moved in the
// world (the per-step drift perturbation relies on that).
//
// F/T (at `*_ft_sensor`, a fixed frame of `*_foot`): the wrench the foot transmits into the ankle,
// i.e. minus MuJoCo's interaction force of the foot's subtree with its parent (cfrc_int after
// mj_rnePostConstraint), moved to the sensor origin and expressed in the sensor frame. Standing
// still, its vertical force is the weight above the foot: (m − m_foot)·g.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "stride/hal/sensor_protocol.hpp"
#include "stride/sim/rng.hpp"
#include "stride/sim/sim_config.hpp"

namespace stride::sim {

// Needs d->cacc (mj_rnePostConstraint) and d->cvel of the same instant.
Eigen::Vector3d body_angular_velocity_local(const mjModel* m, const mjData* d, int body);
Eigen::Vector3d body_specific_force_local(const mjModel* m, const mjData* d, int body);

class SimImu {
 public:
  SimImu(const ImuSimParams& params, Rng rng, double gravity_mps2);

  // Initial AHRS estimate (the true attitude at start-up: the robot boots level and still).
  void reset(const Eigen::Quaterniond& world_q_imu);
  // One sample from the true rate and specific force (IMU frame) over `dt_s`.
  void update(const Eigen::Vector3d& gyro_true_radps, const Eigen::Vector3d& accel_true_mps2,
              double dt_s);
  // The newest sample: noisy rate and specific force, and the AHRS orientation.
  const hal::ImuSample& sample() const { return sample_; }
  const Eigen::Quaterniond& ahrs_world_q_imu() const { return q_; }

 private:
  ImuSimParams p_;
  Rng rng_;
  double g_;
  Eigen::Quaterniond q_{1.0, 0.0, 0.0, 0.0};
  Eigen::Vector3d integral_{0.0, 0.0, 0.0};
  hal::ImuSample sample_{};
};

class SimFt {
 public:
  SimFt(const FtSimParams& params, Rng rng, int foot_body, int sensor_body);
  // Computes the noisy wrench of this instant. Needs cfrc_int (mj_rnePostConstraint).
  const hal::FtSample& measure(const mjModel* m, const mjData* d);
  // The same without noise or bias (ground truth, tests).
  hal::FtSample true_wrench(const mjModel* m, const mjData* d) const;
  const hal::FtSample& sample() const { return sample_; }

 private:
  FtSimParams p_;
  Rng rng_;
  int foot_;
  int sensor_;
  hal::FtSample sample_{};
};

}  // namespace stride::sim
