// Ground-reaction wrench of one foot from the force/torque sensor above it: gravity of the foot
// removed, moved to the sole frame, centre of pressure, and contact with hysteresis.
//
// The sensor (stride_biped: `*_ft_sensor`, a fixed frame of `*_foot` 0.035 m above the sole)
// reports the wrench the foot transmits into the ankle, in its own frame. For a foot at rest,
//   F_sensor = F_ground + m_foot g,   tau_sensor = tau_ground + r_com x (m_foot g)
// (tau about the sensor origin, r_com the foot's CoM seen from the sensor), so the foot's weight is
// taken out first. The ground wrench about the sole origin is tau_sole = tau + p x F with p the
// sensor origin in the sole frame, and the CoP on the sole plane is
//   p_cop = (-tau_sole_y / f_z, tau_sole_x / f_z)
// (S. Kajita et al., "Introduction to Humanoid Robotics", Springer 2014, sec. 3.2, eq. 3.26-3.27:
// ZMP from a 6-axis sensor mounted above the sole, with the sensor height correction).
//
// Contact: on when the normal force rises above contact_on_N, off when it has stayed below
// contact_off_N for contact_off_samples samples (hysteresis and debouncing: neither a noisy sample
// near a threshold nor a chattering foot toggles the contact).
//
// Real-time contract: update() is allocation free.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace stride::control {

struct FootWrenchParams {
  // Wide hysteresis: a landing foot bounces (its load dips to ~15 N for a few milliseconds), and
  // the first touch of a foot can flick 40-50 N for a cycle before it really lands.
  double contact_on_N = 50.0;   // ~17 % of stride_biped's weight
  double contact_off_N = 12.0;  // ~4 %
  // Off only after this many consecutive samples below contact_off_N: an unloading foot chatters
  // on the ground (its load alternating between ~0 and ~50 N from one sample to the next).
  int contact_off_samples = 3;
  // Below this normal force the CoP is meaningless (the division amplifies noise): it is then
  // reported at the sole centre and flagged invalid.
  double min_cop_force_N = 10.0;
};

struct FootWrench {
  bool sensor_valid = false;
  Eigen::Vector3d force_sole_N = Eigen::Vector3d::Zero();    // ground on foot, sole frame
  Eigen::Vector3d torque_sole_Nm = Eigen::Vector3d::Zero();  // about the sole origin, sole frame
  double fz_N = 0.0;                                         // normal force (sole z)
  Eigen::Vector2d cop_sole_m = Eigen::Vector2d::Zero();
  bool cop_valid = false;
  bool contact = false;
};

class FootWrenchEstimator {
 public:
  // sole_T_sensor: the sensor frame seen from the sole; foot_mass_kg and sensor_p_foot_com (the
  // foot's CoM in the sensor frame) describe the mass between the sensor and the ground.
  FootWrenchEstimator(const FootWrenchParams& params, const Eigen::Isometry3d& sole_T_sensor,
                      double foot_mass_kg, const Eigen::Vector3d& sensor_p_foot_com);

  // force/torque: the sensor reading in its frame. world_R_sensor: the sensor's orientation (for
  // the direction of gravity). An invalid reading keeps the contact state and reports zero force.
  const FootWrench& update(const Eigen::Vector3d& force_sensor_N,
                           const Eigen::Vector3d& torque_sensor_Nm, bool valid,
                           const Eigen::Matrix3d& world_R_sensor,
                           const Eigen::Vector3d& gravity_world_mps2);

  void reset(bool contact);
  const FootWrench& last() const { return out_; }
  const FootWrenchParams& params() const { return params_; }

 private:
  FootWrenchParams params_;
  Eigen::Isometry3d sole_T_sensor_;
  double foot_mass_kg_;
  Eigen::Vector3d sensor_p_com_;
  FootWrench out_{};
  int below_off_ = 0;  // consecutive samples below contact_off_N
};

}  // namespace stride::control
