#include "stride/control/step_adjustment.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace stride::control {
namespace {

bool finite(const Eigen::Vector2d& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

}  // namespace

const char* validate(const StepAdjustmentParams& p) {
  if (!(std::isfinite(p.deadband_m) && p.deadband_m >= 0.0)) return "deadband_m must be >= 0";
  if (!(std::isfinite(p.gain) && p.gain >= 0.0 && p.gain <= 10.0)) {
    return "gain must be in [0, 10]";
  }
  if (!(std::isfinite(p.min_radius_m) && p.min_radius_m > 0.0)) return "min_radius_m must be > 0";
  if (!(std::isfinite(p.max_radius_m) && p.max_radius_m > p.min_radius_m)) {
    return "max_radius_m must be > min_radius_m";
  }
  if (!(std::isfinite(p.half_angle_rad) && p.half_angle_rad > 0.0 &&
        p.half_angle_rad < std::numbers::pi)) {
    return "half_angle_rad must be in (0, pi)";
  }
  if (!(std::isfinite(p.retarget_tolerance_m) && p.retarget_tolerance_m >= 0.0)) {
    return "retarget_tolerance_m must be >= 0";
  }
  return "";
}

Eigen::Vector2d deadband_offset(const Eigen::Vector2d& e, const StepAdjustmentParams& p) {
  const double n = e.norm();
  if (!(n > p.deadband_m)) return Eigen::Vector2d::Zero();  // also NaN
  return (p.gain * (n - p.deadband_m) / n) * e;
}

Eigen::Vector2d project_to_sector(const Eigen::Vector2d& world_p, const Pose2& stance, Side side,
                                  const StepAdjustmentParams& p) {
  // Stance sole frame, then the sector frame: u along the outward lateral axis (toward the swing
  // foot's side), v forward; phi measured from u, positive forward.
  const Eigen::Vector2d rel = inverse_transform_point(stance, world_p);
  const double s = outward_sign(side);
  const double u = s * rel.y();
  const double v = rel.x();
  double r = std::hypot(u, v);
  double phi = std::atan2(v, u);
  if (std::abs(phi) > p.half_angle_rad) {
    // Nearest point of the boundary ray: the projection on it (0 behind the apex).
    const double over = std::abs(phi) - p.half_angle_rad;
    r = over < 0.5 * std::numbers::pi ? r * std::cos(over) : 0.0;
    phi = std::copysign(p.half_angle_rad, phi);
  }
  r = std::clamp(r, p.min_radius_m, p.max_radius_m);
  const Eigen::Vector2d out_rel(r * std::sin(phi), s * r * std::cos(phi));
  return transform_point(stance, out_rel);
}

StepAdjustmentResult adjust_step(const Eigen::Vector3d& dcm_error_m, const Footstep& nominal,
                                 const Footstep& stance, const SteppingLimits& limits,
                                 const StepAdjustmentParams& p) {
  StepAdjustmentResult out;
  out.target = nominal;
  const Eigen::Vector2d e = dcm_error_m.head<2>();  // the vertical error is dropped
  if (!finite(e) || stance.side == nominal.side) {
    out.infeasible = !finite(e) || stance.side == nominal.side;
    return out;
  }
  const Eigen::Vector2d offset = deadband_offset(e, p);
  if (offset.isZero(0.0)) return out;

  const Eigen::Vector2d wanted = translation(nominal.world_T_sole) + offset;
  const Eigen::Vector2d in_sector = project_to_sector(wanted, stance.world_T_sole, nominal.side, p);
  Footstep step = nominal;
  step.world_T_sole.x_m = in_sector.x();
  step.world_T_sole.y_m = in_sector.y();
  const Footstep feasible = limits.project_to_feasible(stance, step);
  const Feasibility f = limits.check(stance, feasible);
  if (!f.ok) {
    out.infeasible = true;
    return out;
  }
  out.target = feasible;
  out.offset_m = translation(feasible.world_T_sole) - translation(nominal.world_T_sole);
  out.adjusted = true;
  out.clamped =
      (translation(feasible.world_T_sole) - wanted).norm() > 1e-9 ||
      std::abs(wrap_angle(feasible.world_T_sole.yaw_rad - nominal.world_T_sole.yaw_rad)) > 1e-12;
  return out;
}

}  // namespace stride::control
