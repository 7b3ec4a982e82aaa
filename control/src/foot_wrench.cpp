#include "stride/control/foot_wrench.hpp"

#include <algorithm>
#include <cmath>

namespace stride::control {

FootWrenchEstimator::FootWrenchEstimator(const FootWrenchParams& params,
                                         const Eigen::Isometry3d& sole_T_sensor,
                                         double foot_mass_kg,
                                         const Eigen::Vector3d& sensor_p_foot_com)
    : params_(params),
      sole_T_sensor_(sole_T_sensor),
      foot_mass_kg_(foot_mass_kg),
      sensor_p_com_(sensor_p_foot_com) {}

void FootWrenchEstimator::reset(bool contact) {
  out_ = {};
  out_.contact = contact;
  below_off_ = 0;
}

const FootWrench& FootWrenchEstimator::update(const Eigen::Vector3d& force_sensor_N,
                                              const Eigen::Vector3d& torque_sensor_Nm, bool valid,
                                              const Eigen::Matrix3d& world_R_sensor,
                                              const Eigen::Vector3d& gravity_world_mps2) {
  valid = valid && force_sensor_N.allFinite() && torque_sensor_Nm.allFinite();
  out_.sensor_valid = valid;
  if (!valid) {
    // Nothing known about the load: keep the contact decision, report no force.
    out_.force_sole_N.setZero();
    out_.torque_sole_Nm.setZero();
    out_.fz_N = 0.0;
    out_.cop_sole_m.setZero();
    out_.cop_valid = false;
    return out_;
  }
  // The foot's weight in the sensor frame, and its moment about the sensor origin.
  const Eigen::Vector3d weight_s =
      world_R_sensor.transpose() * (foot_mass_kg_ * gravity_world_mps2);
  const Eigen::Vector3d f_ground_s = force_sensor_N - weight_s;
  const Eigen::Vector3d tau_ground_s = torque_sensor_Nm - sensor_p_com_.cross(weight_s);
  // To the sole frame: rotate, then move the moment's reference point to the sole origin.
  const Eigen::Matrix3d R = sole_T_sensor_.linear();
  const Eigen::Vector3d p = sole_T_sensor_.translation();
  out_.force_sole_N = R * f_ground_s;
  out_.torque_sole_Nm = R * tau_ground_s + p.cross(out_.force_sole_N);
  out_.fz_N = out_.force_sole_N.z();
  if (out_.fz_N >= params_.min_cop_force_N) {
    out_.cop_sole_m = {-out_.torque_sole_Nm.y() / out_.fz_N, out_.torque_sole_Nm.x() / out_.fz_N};
    out_.cop_valid = true;
  } else {
    out_.cop_sole_m.setZero();
    out_.cop_valid = false;
  }
  below_off_ = out_.fz_N < params_.contact_off_N ? below_off_ + 1 : 0;
  if (out_.contact) {
    if (below_off_ >= std::max(params_.contact_off_samples, 1)) out_.contact = false;
  } else if (out_.fz_N > params_.contact_on_N) {
    out_.contact = true;
  }
  return out_;
}

}  // namespace stride::control
