#include "stride/control/com_correction.hpp"

#include <algorithm>

#include "stride/control/trajectory_correction.hpp"

namespace stride::control {

double correction_profile_accel(double t, double t1, double t2) {
  if (!(t2 > t1) || t < t1 || t > t2) return 0.0;
  const double T = t2 - t1;
  const double u = (t - t1) / T;
  return (6.0 - 12.0 * u) / (T * T);
}

ComCorrection com_correction(double t, double t1, double t2, const Eigen::Vector2d& delta,
                             double omega) {
  ComCorrection c;
  const double s = correction_profile(t, t1, t2);
  const double ds = correction_profile_rate(t, t1, t2);
  const double dds = correction_profile_accel(t, t1, t2);
  c.com_m = s * delta;
  c.com_vel_mps = ds * delta;
  c.com_acc_mps2 = dds * delta;
  c.xi_m = c.com_m + c.com_vel_mps / omega;
  c.xi_dot_mps = c.com_vel_mps + c.com_acc_mps2 / omega;
  c.zmp_m = c.com_m - c.com_acc_mps2 / (omega * omega);
  return c;
}

DcmReference offset_reference(const DcmReference& ref, const ComCorrection& c,
                              const Eigen::Vector2d& base) {
  DcmReference r = ref;
  r.com_m += c.com_m - base;
  r.com_vel_mps += c.com_vel_mps;
  r.com_acc_mps2 += c.com_acc_mps2;
  r.xi_m += c.xi_m - base;
  r.xi_dot_mps += c.xi_dot_mps;
  r.cop_m += c.zmp_m - base;
  return r;
}

}  // namespace stride::control
