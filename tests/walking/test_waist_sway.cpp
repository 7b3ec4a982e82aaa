// The waist sway reference of COMAN's swaying experiment (Moro et al., Sec. V, Table I): zero
// before, at and after its ends with zero velocity and acceleration there (no jump of the DCM or
// ZMP reference), the full amplitude reached in the plateau, continuity of the offset and its
// derivatives everywhere (checked against finite differences), and the validation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "stride/control/com_correction.hpp"
#include "stride/control/waist_sway.hpp"

namespace stride::control {
namespace {

constexpr double kOmega = 4.43;  // sqrt(9.81 / 0.50)

WaistSway paper_sway() {
  WaistSway s;
  s.amplitude_m = 0.062;
  s.frequency_hz = 1.05;
  s.cycles = 3.0;
  s.start_s = 4.0;
  return s;
}

TEST(WaistSway, ZeroWithZeroDerivativesAtStartAndEnd) {
  const WaistSway s = paper_sway();
  const double end = sway_end_s(s);
  EXPECT_NEAR(end, 4.0 + 3.0 / 1.05, 1e-12);
  for (const double t : {0.0, 3.999, 4.0, end, end + 0.001, 100.0}) {
    const SwaySample y = sway_at(s, t);
    EXPECT_EQ(y.offset_m, 0.0) << t;
    EXPECT_EQ(y.velocity_mps, 0.0) << t;
    EXPECT_EQ(y.acceleration_mps2, 0.0) << t;
  }
  // Just inside the ends: small, and the smaller the closer (e, e', e'' vanish at the ends).
  for (const double t : {4.0 + 1e-4, end - 1e-4}) {
    const SwaySample y = sway_at(s, t);
    EXPECT_LT(std::abs(y.offset_m), 1e-9) << t;
    EXPECT_LT(std::abs(y.velocity_mps), 1e-6) << t;
    EXPECT_LT(std::abs(y.acceleration_mps2), 1e-3) << t;
  }
}

TEST(WaistSway, ReachesThePeakAmplitudeInThePlateau) {
  const WaistSway s = paper_sway();
  double max = 0.0, min = 0.0;
  int full_peaks = 0;
  for (int k = 0; k < 6; ++k) {
    // Peaks of sin at (k + 1/2) / 2 cycles.
    const double t = s.start_s + (0.25 + 0.5 * k) / s.frequency_hz;
    const double y = sway_at(s, t).offset_m;
    if (std::abs(std::abs(y) - s.amplitude_m) < 1e-12) ++full_peaks;
  }
  EXPECT_EQ(full_peaks, 4);  // the middle two cycles; the first and last peak are in the ramps
  for (double t = s.start_s; t < sway_end_s(s); t += 1e-4) {
    const double y = sway_at(s, t).offset_m;
    max = std::max(max, y);
    min = std::min(min, y);
  }
  EXPECT_NEAR(max, s.amplitude_m, 1e-6);
  EXPECT_NEAR(min, -s.amplitude_m, 1e-6);
  EXPECT_LE(max, s.amplitude_m + 1e-12);
}

TEST(WaistSway, DerivativesMatchFiniteDifferencesAndAreContinuous) {
  const WaistSway s = paper_sway();
  const double h = 1e-6;
  double max_dv = 0.0, max_da = 0.0;
  SwaySample prev = sway_at(s, s.start_s - 0.1);
  const double dt = 1e-4;
  for (double t = s.start_s - 0.1; t < sway_end_s(s) + 0.1; t += dt) {
    const SwaySample y = sway_at(s, t);
    const SwaySample a = sway_at(s, t - h), b = sway_at(s, t + h);
    EXPECT_NEAR(y.velocity_mps, (b.offset_m - a.offset_m) / (2.0 * h), 1e-6) << t;
    EXPECT_NEAR(y.acceleration_mps2, (b.velocity_mps - a.velocity_mps) / (2.0 * h), 1e-4) << t;
    // No jump from one sample to the next (across the ramps' joints and both ends).
    max_dv = std::max(max_dv, std::abs(y.velocity_mps - prev.velocity_mps));
    max_da = std::max(max_da, std::abs(y.acceleration_mps2 - prev.acceleration_mps2));
    prev = y;
  }
  // Bounded by the largest jerk, A (2 pi f)^3 times a few, over one dt.
  const double w = 2.0 * std::numbers::pi * s.frequency_hz;
  EXPECT_LT(max_dv, 2.0 * s.amplitude_m * w * w * dt);
  EXPECT_LT(max_da, 5.0 * s.amplitude_m * w * w * w * dt);
}

TEST(WaistSway, OffsetAlongTheAxisWithItsDcmAndZmp) {
  const WaistSway s = paper_sway();
  const Eigen::Vector2d axis(-std::sin(0.3), std::cos(0.3));
  const double t = s.start_s + 1.3;
  const SwaySample y = sway_at(s, t);
  const ComCorrection c = sway_offset(s, t, axis, kOmega);
  EXPECT_NEAR((c.com_m - y.offset_m * axis).norm(), 0.0, 1e-15);
  EXPECT_NEAR((c.xi_m - (y.offset_m + y.velocity_mps / kOmega) * axis).norm(), 0.0, 1e-15);
  EXPECT_NEAR((c.zmp_m - (y.offset_m - y.acceleration_mps2 / (kOmega * kOmega)) * axis).norm(), 0.0,
              1e-15);
  // Added to a standing reference by offset_reference with no base.
  DcmReference r;
  r.com_m = Eigen::Vector2d(0.1, 0.2);
  r.xi_m = r.com_m;
  r.cop_m = r.com_m;
  const DcmReference o = offset_reference(r, c, Eigen::Vector2d::Zero());
  EXPECT_NEAR((o.com_m - r.com_m - c.com_m).norm(), 0.0, 1e-15);
  EXPECT_NEAR((o.cop_m - r.cop_m - c.zmp_m).norm(), 0.0, 1e-15);
  // Outside the sway: nothing.
  EXPECT_EQ(sway_offset(s, 1.0, axis, kOmega).xi_m.norm(), 0.0);
}

TEST(WaistSway, Validation) {
  EXPECT_STREQ(validate(paper_sway()), "");
  WaistSway s = paper_sway();
  s.amplitude_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_STRNE(validate(s), "");
  s = paper_sway();
  s.amplitude_m = kMaxSwayAmplitude_m + 0.01;
  EXPECT_STRNE(validate(s), "");
  s.amplitude_m = -0.01;
  EXPECT_STRNE(validate(s), "");
  s = paper_sway();
  s.frequency_hz = 0.0;
  EXPECT_STRNE(validate(s), "");
  s.frequency_hz = 10.0;
  EXPECT_STRNE(validate(s), "");
  s = paper_sway();
  s.cycles = 0.0;
  EXPECT_STRNE(validate(s), "");
  s = paper_sway();
  s.ramp_cycles = 2.0;  // more than half of 3 cycles
  EXPECT_STRNE(validate(s), "");
  s.start_s = std::numeric_limits<double>::infinity();
  EXPECT_STRNE(validate(s), "");
}

}  // namespace
}  // namespace stride::control
