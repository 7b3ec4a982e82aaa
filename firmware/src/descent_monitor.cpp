#include "stride/firmware/descent_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace stride::firmware {

DescentMonitor::DescentMonitor(const DescentMonitorParams& params) : p_(params) {}

void DescentMonitor::begin_episode() {
  max_descent_mps_ = std::max(0.0, -v_mps_);
  rest_s_ = 0.0;
}

void DescentMonitor::update(const DescentSample& s) {
  const double dt_s = s.dt_s;
  const auto& q = s.world_q_imu_wxyz;
  const auto& f = s.accel_mps2;
  if (!(dt_s > 0.0)) return;
  const double n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  if (!(n2 > 0.0) || !std::isfinite(n2) || !std::isfinite(f[0]) || !std::isfinite(f[1]) ||
      !std::isfinite(f[2])) {
    return;
  }
  // The world z row of the rotation matrix of q (w, x, y, z), scaled for a q of any norm.
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double r20 = 2.0 * (x * z - w * y) / n2;
  const double r21 = 2.0 * (y * z + w * x) / n2;
  const double r22 = 1.0 - 2.0 * (x * x + y * y) / n2;
  const double a_up = r20 * f[0] + r21 * f[1] + r22 * f[2] - p_.gravity_mps2;
  if (s.up) {
    // A step's bob or a bump is no bias: each sample's say is bounded, and so is the bias.
    const double sample = std::clamp(a_up, -p_.max_bias_mps2, p_.max_bias_mps2);
    bias_mps2_ += (sample - bias_mps2_) * std::min(1.0, dt_s / p_.bias_time_constant_s);
    v_mps_ += (a_up - bias_mps2_) * dt_s;
    v_mps_ -= v_mps_ * std::min(1.0, dt_s / p_.leak_time_s);
    rest_s_ = 0.0;
    return;
  }
  if (s.accel_saturated) {
    v_mps_ = 0.0;
    rest_s_ = 0.0;
    return;
  }
  v_mps_ += (a_up - bias_mps2_) * dt_s;
  rest_s_ = s.at_rest ? rest_s_ + dt_s : 0.0;
  if (rest_s_ >= p_.rest_time_s) v_mps_ = 0.0;
  max_descent_mps_ = std::max(max_descent_mps_, -v_mps_);
}

}  // namespace stride::firmware
