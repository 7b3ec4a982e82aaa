#include "stride/control/attitude_compliance.hpp"

#include <algorithm>
#include <cmath>

#include "stride/control/footstep.hpp"

namespace stride::control {
namespace {

// R~ of the paper: the rotation with its vertical row replaced, so that z is kept.
Eigen::Matrix3d height_keeping(const Eigen::Matrix3d& R) {
  Eigen::Matrix3d Rt = R;
  Rt.row(2) << 0.0, 0.0, 1.0;
  return Rt;
}

}  // namespace

const char* validate(const AttitudeComplianceParams& p) {
  if (!(std::isfinite(p.mu) && p.mu >= 0.0 && p.mu < 1.0)) {
    return "attitude_compliance.mu must be in [0, 1)";
  }
  if (!(std::isfinite(p.filter_s) && p.filter_s >= 0.0)) {
    return "attitude_compliance.filter_s must be >= 0";
  }
  return "";
}

PitchRoll pitch_roll_of(const Eigen::Matrix3d& R) {
  return {std::asin(std::clamp(-R(2, 0), -1.0, 1.0)), std::atan2(R(2, 1), R(2, 2))};
}

Eigen::Matrix3d compliance_rotation(const PitchRoll& m, double mu, double yaw_rad) {
  const Eigen::Matrix3d Rz =
      Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d local = (Eigen::AngleAxisd(mu * m.pitch_rad, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(mu * m.roll_rad, Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
  return Rz * local * Rz.transpose();
}

ReferenceTriple comply_attitude(const ReferenceTriple& ref, const PitchRoll& measured, double mu) {
  const Eigen::Vector3d c = ref.world_T_pelvis.translation();
  const Eigen::Matrix3d R =
      compliance_rotation(measured, mu, heading_of(ref.world_T_pelvis.linear()));
  const Eigen::Matrix3d Rt = height_keeping(R);
  const Eigen::Vector3d p_r = ref.world_T_rfoot.translation() - c;
  const Eigen::Vector3d p_l = ref.world_T_lfoot.translation() - c;
  const Eigen::Vector3d v = 0.5 * (Eigen::Matrix3d::Identity() - Rt) * (p_r - p_l);
  ReferenceTriple out = ref;
  out.world_T_pelvis.linear() = R * ref.world_T_pelvis.linear();
  out.world_T_rfoot.translation() = c + Rt * p_r + v;
  out.world_T_lfoot.translation() = c + Rt * p_l - v;
  return out;
}

Eigen::Vector3d pelvis_shift_m(const ReferenceTriple& ref, const PitchRoll& measured, double mu) {
  const ReferenceTriple t = comply_attitude(ref, measured, mu);
  return ref.world_T_rfoot.translation() - t.world_T_rfoot.translation();
}

}  // namespace stride::control
