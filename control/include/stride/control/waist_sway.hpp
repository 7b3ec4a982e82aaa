// The lateral waist sway of COMAN's "fixed frequency swaying waist experiment": while the robot
// stands on both feet, a few cycles of a sinusoidal lateral offset of the waist (here the CoM
// reference) along the stance frame's y axis, at a frequency slightly above 1 Hz.
//
// Moro et al., "Compliant attitude control and stepping strategy for balance recovery with the
// humanoid COMAN", Sec. V (Table I): three cycles, the amplitude raised until the robot falls,
// for mu = 0 .. 0.6 of the compliant attitude control (attitude_compliance).
//
// y(t) = A e(t) sin(2 pi f (t - t0)) on [t0, t0 + cycles / f], zero outside, with an envelope e
// that rises 0 -> 1 over the first ramp_cycles / f and falls back over the last (minimum jerk,
// 10 u^3 - 15 u^4 + 6 u^5, whose first and second derivatives vanish at both ends), 1 between.
// Why an envelope: the offset goes into the DCM reference, xi = c + c' / omega, and into its ZMP,
// z = c - c'' / omega^2 (LIPM, Eq. 3 of the HRP-2 papers). A bare sine started at zero has a
// velocity jump of 2 pi f A at t0: the DCM reference would jump by 2 pi f A / omega (~0.09 m for
// A = 0.06 m at 1.05 Hz, omega = 4.4 rad/s), a step input to the DCM stabilizer that is itself a
// push. With e, e', e'' zero at both ends the offset, its velocity and its acceleration (so the
// reference's DCM and ZMP) are continuous, at start and end alike. The peaks in the plateau reach
// the full amplitude (with 3 cycles and a half-cycle ramp, the four peaks of the middle two).
//
// Pure and allocation free.
#pragma once

#include <Eigen/Core>

#include "stride/control/com_correction.hpp"

namespace stride::control {

struct WaistSway {
  double amplitude_m = 0.0;    // A: peak lateral offset (+y of the stance frame first)
  double frequency_hz = 1.05;  // f
  double cycles = 3.0;         // duration cycles / f
  double ramp_cycles = 0.5;    // envelope rise (and fall) time, in cycles; <= cycles / 2
  double start_s = 0.0;        // t0
  // The balance-recovery steps (disturbance monitor) are suspended during the sway: the paper's
  // experiment keeps the feet where they are, the limit is a fall or a foot that tips.
  bool hold_feet = true;
};

// The largest amplitude, and the frequency range, that validate() accepts.
inline constexpr double kMaxSwayAmplitude_m = 0.20;
inline constexpr double kMinSwayFrequency_hz = 0.1;
inline constexpr double kMaxSwayFrequency_hz = 3.0;
inline constexpr double kMaxSwayCycles = 20.0;

// Empty string when usable, else what is wrong (a static string): finite numbers, 0 <= amplitude
// <= kMaxSwayAmplitude_m, frequency in [kMinSwayFrequency_hz, kMaxSwayFrequency_hz], 0 < cycles
// <= kMaxSwayCycles, 0 < ramp_cycles <= cycles / 2.
const char* validate(const WaistSway& sway);

inline double sway_end_s(const WaistSway& s) { return s.start_s + s.cycles / s.frequency_hz; }

struct SwaySample {
  double offset_m = 0.0;
  double velocity_mps = 0.0;
  double acceleration_mps2 = 0.0;
};

// y(t) and its derivatives (zero outside [t0, end]).
SwaySample sway_at(const WaistSway& sway, double t_s);

// The sway at t as an offset of the CoM reference along the unit horizontal axis `axis`, with its
// consequences for a LIPM of natural frequency omega_radps (> 0): DCM, DCM rate and ZMP (see
// com_correction.hpp; add it with offset_reference(ref, c, 0)).
ComCorrection sway_offset(const WaistSway& sway, double t_s, const Eigen::Vector2d& axis,
                          double omega_radps);

}  // namespace stride::control
