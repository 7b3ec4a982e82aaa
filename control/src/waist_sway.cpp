#include "stride/control/waist_sway.hpp"

#include <cmath>
#include <numbers>

namespace stride::control {

const char* validate(const WaistSway& s) {
  if (!std::isfinite(s.amplitude_m) || !std::isfinite(s.frequency_hz) || !std::isfinite(s.cycles) ||
      !std::isfinite(s.ramp_cycles) || !std::isfinite(s.start_s)) {
    return "sway: non-finite value";
  }
  if (s.amplitude_m < 0.0 || s.amplitude_m > kMaxSwayAmplitude_m) {
    return "sway: amplitude_m out of [0, 0.20]";
  }
  if (s.frequency_hz < kMinSwayFrequency_hz || s.frequency_hz > kMaxSwayFrequency_hz) {
    return "sway: frequency_hz out of [0.1, 3.0]";
  }
  if (!(s.cycles > 0.0) || s.cycles > kMaxSwayCycles) return "sway: cycles out of (0, 20]";
  if (!(s.ramp_cycles > 0.0) || s.ramp_cycles > 0.5 * s.cycles) {
    return "sway: ramp_cycles out of (0, cycles / 2]";
  }
  return "";
}

namespace {

// Minimum-jerk rise on u in [0, 1]: value, d/du, d2/du2.
void rise(double u, double* e, double* de, double* dde) {
  const double u2 = u * u;
  *e = u2 * u * (10.0 - 15.0 * u + 6.0 * u2);
  *de = 30.0 * u2 * (1.0 - 2.0 * u + u2);
  *dde = 60.0 * u * (1.0 - 3.0 * u + 2.0 * u2);
}

}  // namespace

SwaySample sway_at(const WaistSway& s, double t) {
  SwaySample out;
  const double T = s.cycles / s.frequency_hz;
  const double tau = t - s.start_s;
  if (!(tau > 0.0) || !(tau < T)) return out;
  // Envelope e(tau): up over the first ramp, down over the last (mirror image), 1 between.
  const double R = s.ramp_cycles / s.frequency_hz;
  double e = 1.0, de = 0.0, dde = 0.0;
  if (tau < R) {
    rise(tau / R, &e, &de, &dde);
    de /= R;
    dde /= R * R;
  } else if (tau > T - R) {
    rise((T - tau) / R, &e, &de, &dde);
    de = -de / R;
    dde /= R * R;
  }
  const double w = 2.0 * std::numbers::pi * s.frequency_hz;
  const double sn = std::sin(w * tau), cs = std::cos(w * tau);
  const double A = s.amplitude_m;
  out.offset_m = A * e * sn;
  out.velocity_mps = A * (de * sn + e * w * cs);
  out.acceleration_mps2 = A * (dde * sn + 2.0 * de * w * cs - e * w * w * sn);
  return out;
}

ComCorrection sway_offset(const WaistSway& s, double t, const Eigen::Vector2d& axis, double omega) {
  const SwaySample y = sway_at(s, t);
  ComCorrection c;
  c.com_m = y.offset_m * axis;
  c.com_vel_mps = y.velocity_mps * axis;
  c.com_acc_mps2 = y.acceleration_mps2 * axis;
  c.xi_m = c.com_m + c.com_vel_mps / omega;
  c.xi_dot_mps = c.com_vel_mps + c.com_acc_mps2 / omega;
  c.zmp_m = c.com_m - c.com_acc_mps2 / (omega * omega);
  return c;
}

}  // namespace stride::control
