#include "stride/sim/gantry.hpp"

#include <cmath>

namespace stride::sim {

Gantry::Gantry(const GantryParams& params, const GantrySpec& spec, int pelvis_body,
               double hang_height_m)
    : p_(params), spec_(spec), pelvis_(pelvis_body), hang_height_m_(hang_height_m) {}

void Gantry::engage(const Eigen::Vector3d& anchor_pos, const Eigen::Quaterniond& anchor_q) {
  engaged_ = true;
  anchor_pos_ = anchor_pos;
  anchor_q_ = anchor_q.normalized();
}

void Gantry::command_release(double t_s) {
  if (!spec_.enabled || !spec_.release_on_command || released_) return;
  if (t_s < spec_.release_s) {
    spec_.release_s = t_s;
    released_by_command_ = true;
  }
}

void Gantry::apply(double t_s, const mjModel* m, mjData* d) {
  if (!spec_.enabled) return;
  const mjtNum* xp = d->xpos + 3 * pelvis_;
  const Eigen::Vector3d pos(xp[0], xp[1], xp[2]);
  if (engaged_ && !released_ && t_s >= spec_.release_s) {
    engaged_ = false;
    released_ = true;
    released_at_s_ = t_s;
  }
  if (!engaged_ && released_ && spec_.catch_height_m && pos.z() < *spec_.catch_height_m) {
    // The rope catches: the trolley is above the robot, the hoist pulls to the hanging height
    // and the harness turns the pelvis upright with its current heading.
    const mjtNum* r = d->xmat + 9 * pelvis_;
    const double yaw = std::atan2(r[3], r[0]);
    engage(Eigen::Vector3d(pos.x(), pos.y(),
                           hang_height_m_ + sag_m(mj_getTotalmass(m), -m->opt.gravity[2])),
           Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())));
    ++catches_;
  }
  if (!engaged_) return;

  mjtNum vel[6];  // [angular; linear], world frame, at the body origin
  mj_objectVelocity(m, d, mjOBJ_BODY, pelvis_, vel, 0);
  const Eigen::Vector3d w(vel[0], vel[1], vel[2]);
  const Eigen::Vector3d v(vel[3], vel[4], vel[5]);
  Eigen::Vector3d f = p_.stiffness_N_per_m * (anchor_pos_ - pos) - p_.damping_Ns_per_m * v;
  if (f.norm() > p_.max_force_N) f *= p_.max_force_N / f.norm();

  const mjtNum* xq = d->xquat + 4 * pelvis_;
  const Eigen::Quaterniond q(xq[0], xq[1], xq[2], xq[3]);
  // Rotation error as a world-frame rotation vector from the current to the anchor attitude.
  const Eigen::AngleAxisd err(anchor_q_ * q.conjugate());
  double angle = err.angle();
  Eigen::Vector3d axis = err.axis();
  if (angle > M_PI) {
    angle = 2.0 * M_PI - angle;
    axis = -axis;
  }
  Eigen::Vector3d tau = p_.rot_stiffness_Nm_per_rad * angle * axis - p_.rot_damping_Nms_per_rad * w;
  if (tau.norm() > p_.max_torque_Nm) tau *= p_.max_torque_Nm / tau.norm();

  // xfrc_applied acts at the body's CoM: move the force from the pelvis origin (where the harness
  // is tied) to the CoM, adding the moment of the offset.
  const mjtNum* ci = d->xipos + 3 * pelvis_;
  const Eigen::Vector3d arm = pos - Eigen::Vector3d(ci[0], ci[1], ci[2]);
  tau += arm.cross(f);
  mjtNum* out = d->xfrc_applied + 6 * pelvis_;
  for (int k = 0; k < 3; ++k) {
    out[k] += f[k];
    out[3 + k] += tau[k];
  }
}

}  // namespace stride::sim
