// The CoM's share of a trajectory-following correction: the cubic offset of Eq. 7 added to the
// CoM reference, and what it does to the DCM and the ZMP of that reference.
//
// Moulard, Lamiraux, Stasse, "Trajectory following for legged robots" (BioRob 2012), Sec. IV-e:
// the corrected CoM is c'(t) = c(t) + Delta(t) (Eq. 6), Delta the cubic of Eq. 7
// (Delta(t1) = 0, Delta'(t1) = Delta'(t2) = 0, Delta(t2) = (dx_x, dx_y)), applied "during the
// ZMP shift" of the step whose swing foot is corrected first. The LIPM is linear (Eq. 3,
// z = c - (z_c / g) c''), so the corrected ZMP is z'(t) = z(t) + Delta(t) - Delta''(t) / omega^2:
// a correction is only as feasible as that ZMP is supported, which the caller checks. With the
// DCM xi = c + c' / omega the corrected DCM is xi + Delta + Delta' / omega.
//
// The cubic's acceleration is 6 dx / T^2 at both ends, so the ZMP offset there is
// 6 |dx| / (omega T)^2: over a 0.2 s double support alone a 2 cm correction would move the ZMP
// by ~17 cm, over a 0.9 s step by ~0.8 cm. The caller picks the window accordingly.
//
// Pure and allocation free.
#pragma once

#include <Eigen/Core>

#include "stride/control/dcm_planner.hpp"

namespace stride::control {

struct ComCorrection {
  Eigen::Vector2d com_m = Eigen::Vector2d::Zero();         // Delta(t)
  Eigen::Vector2d com_vel_mps = Eigen::Vector2d::Zero();   // Delta'(t)
  Eigen::Vector2d com_acc_mps2 = Eigen::Vector2d::Zero();  // Delta''(t)
  Eigen::Vector2d xi_m = Eigen::Vector2d::Zero();          // Delta + Delta' / omega
  Eigen::Vector2d xi_dot_mps = Eigen::Vector2d::Zero();    // Delta' + Delta'' / omega
  Eigen::Vector2d zmp_m = Eigen::Vector2d::Zero();         // Delta - Delta'' / omega^2 (Eq. 3)
};

// Second derivative of Eq. 7's normalised cubic s(t) = 3 u^2 - 2 u^3 (1/s^2), zero outside
// [t1, t2] (where s is held at 0 or 1).
double correction_profile_accel(double t_s, double t1_s, double t2_s);

// Delta(t) = s(t) delta_m on [t1, t2] and its consequences for a LIPM of natural frequency
// omega_radps (> 0).
ComCorrection com_correction(double t_s, double t1_s, double t2_s, const Eigen::Vector2d& delta_m,
                             double omega_radps);

// `ref` with the offset `c` added to each of its terms, less `base_m` on the positions (the CoM,
// DCM and CoP): the reference of a plan that was made already moved by base_m (see
// WalkingController::correct_trajectory).
DcmReference offset_reference(const DcmReference& ref, const ComCorrection& c,
                              const Eigen::Vector2d& base_m);

}  // namespace stride::control
