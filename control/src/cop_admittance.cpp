#include "stride/control/cop_admittance.hpp"

#include <algorithm>
#include <cmath>

namespace stride::control {
namespace {

// One step of x_dot = u - x / T from x with u held over dt; returns the new x. T <= 0: no leak.
double leaky_step(double x, double u, double dt, double T) {
  if (!(T > 0.0)) return x + u * dt;
  const double e = std::exp(-dt / T);
  return x * e + T * (1.0 - e) * u;
}

void foot_step(const CopAdmittanceParams& p, double dt, bool contact, const FootCop& desired,
               const FootCop& measured, AnkleOffsets* a) {
  double u_roll = 0.0;
  double u_pitch = 0.0;
  const bool loaded = contact && measured.fz_N >= p.min_loaded_force_N &&
                      measured.cop_sole_m.allFinite() && std::isfinite(measured.fz_N) &&
                      desired.cop_sole_m.allFinite() && std::isfinite(desired.fz_N);
  if (loaded) {
    // Ground-reaction torque about the ankle, sole frame: tau = (y fz, -x fz).
    const double roll_meas = measured.cop_sole_m.y() * measured.fz_N;
    const double pitch_meas = -measured.cop_sole_m.x() * measured.fz_N;
    const double roll_des = desired.cop_sole_m.y() * desired.fz_N;
    const double pitch_des = -desired.cop_sole_m.x() * desired.fz_N;
    u_roll = (roll_meas - roll_des) / p.roll_damping_Nms_per_rad;
    u_pitch = (pitch_meas - pitch_des) / p.pitch_damping_Nms_per_rad;
  }
  const double lim = p.max_ankle_offset_rad;
  a->roll_rad = std::clamp(leaky_step(a->roll_rad, u_roll, dt, p.ankle_leak_time_s), -lim, lim);
  a->pitch_rad = std::clamp(leaky_step(a->pitch_rad, u_pitch, dt, p.ankle_leak_time_s), -lim, lim);
  const double leak = p.ankle_leak_time_s > 0.0 ? 1.0 / p.ankle_leak_time_s : 0.0;
  // At a clamp the offset does not move outward: report the rate it actually has.
  auto rate = [&](double x, double u) {
    const double r = u - x * leak;
    return (x >= lim && r > 0.0) || (x <= -lim && r < 0.0) ? 0.0 : r;
  };
  a->roll_rate_radps = rate(a->roll_rad, u_roll);
  a->pitch_rate_radps = rate(a->pitch_rad, u_pitch);
}

}  // namespace

CopAdmittance::CopAdmittance(const CopAdmittanceParams& params) : params_(params) {}

void CopAdmittance::reset() { out_ = {}; }

CopAdmittanceOutput CopAdmittance::update(const CopAdmittanceInput& in) {
  const CopAdmittanceParams& p = params_;
  const double dt = std::isfinite(in.dt_s) && in.dt_s > 0.0 ? in.dt_s : 0.0;
  foot_step(p, dt, in.left_contact, in.left_desired, in.left_measured, &out_.left);
  foot_step(p, dt, in.right_contact, in.right_desired, in.right_measured, &out_.right);

  Eigen::Vector2d u = Eigen::Vector2d::Zero();
  if (in.zmp_valid && in.zmp_measured_m.allFinite() && in.zmp_desired_m.allFinite()) {
    u = p.com_gain_per_s * (in.zmp_measured_m - in.zmp_desired_m);
  }
  Eigen::Vector2d offset;
  for (int i = 0; i < 2; ++i)
    offset[i] = leaky_step(out_.com_offset_m[i], u[i], dt, p.com_leak_time_s);
  const double leak = p.com_leak_time_s > 0.0 ? 1.0 / p.com_leak_time_s : 0.0;
  const double n = offset.norm();
  Eigen::Vector2d rate = u - offset * leak;
  if (n > p.max_com_offset_m) {
    offset *= p.max_com_offset_m / n;
    // On the bound the offset only moves along it or back inside: drop the outward rate.
    const Eigen::Vector2d radial = offset / offset.norm();
    rate -= std::max(0.0, rate.dot(radial)) * radial;
  }
  out_.com_offset_rate_mps = rate;
  out_.com_offset_m = offset;
  return out_;
}

}  // namespace stride::control
