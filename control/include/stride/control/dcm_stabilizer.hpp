// DCM tracking: PI feedback from the DCM error to the desired ZMP (= CoP = eCMP), clamped to the
// support polygon, and its split between the two feet in double support.
//
// Control law (constant omega, horizontal components):
//   r_zmp_des = r_cop_ref + (1 + kp / omega) (xi - xi_ref) + (ki / omega) integral(xi - xi_ref)
// Derivation (Englsberger, Ott, Albu-Schaeffer, "Three-dimensional bipedal walking control based
// on divergent component of motion", IEEE T-RO 2015, DCM tracking controller): ask for
// xi_dot = xi_dot_ref - kp e - ki integral(e), with e = xi - xi_ref, and invert
// xi_dot = omega (xi - r) with r_ref = xi_ref - xi_dot_ref / omega. With a perfect ZMP the error
// then obeys e_dot = -kp e - ki integral(e): stable for kp, ki > 0, gains in 1/s and 1/s^2.
// ESCHER (Hopkins et al., Humanoids 2015, Sec. IV-C) tracks the DCM with this kind of VRP PI
// feedback, "proportional-integral gains of 3 m/m and 1 m/m.s", and "to prevent windup, the
// integral action is disabled during single support and heel-strike": the integral is frozen
// there (held, not reset; by default the held value still acts, see apply_frozen_integral).
// Their units suggest gains that multiply the error directly, r = r_ref + Kp e + Ki integral(e),
// whose closed loop is e_dot = -omega (Kp - 1) e - omega Ki integral(e): kp_per_s = omega (Kp - 1)
// and ki_per_s2 = omega Ki convert. The defaults take kp = 3, ki = 1 in the form above.
//
// Anti-windup, besides the freeze: the integral leaks (time constant integral_leak_time_s), its
// norm is clamped, and it does not grow while the desired ZMP is saturated by the polygon.
//
// Support polygon: the convex hull of the contacting sole rectangles, each shrunk by
// support_margin_m. Double-support split by the ratio of the ZMP's distances to the two soles, as
// in the ZMP distribution of Kajita et al., "Biped walking stabilization based on linear inverted
// pendulum tracking" (IROS 2010): the right foot's share is
//   alpha = d_left / (d_left + d_right)   (d: distance from the ZMP to each sole),
// each foot gets that share of the vertical force, and a CoP inside its sole such that
// (1 - alpha) cop_left + alpha cop_right = zmp. When the distance ratio admits no such pair
// (feet far apart fore and aft, ZMP near the hull's edge), alpha moves to the nearest value that
// does; WrenchSplit::residual_m reports any remaining mismatch.
//
// Real-time contract: update() and distribute() are allocation free.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "stride/control/convex_polygon.hpp"
#include "stride/control/footstep.hpp"

namespace stride::control {

struct DcmStabilizerParams {
  double kp_per_s = 3.0;  // ESCHER Sec. IV-C
  double ki_per_s2 = 1.0;
  double integral_limit_m_s = 0.05;  // bound on |integral(xi - xi_ref)|
  double integral_leak_time_s = 5.0;
  // While frozen (single support, heel-strike) the held integral still acts; false: it is left
  // out of the ZMP until the next double support (the other reading of "disabled").
  bool apply_frozen_integral = true;
  double support_margin_m = 0.01;  // keep the desired ZMP this far inside the sole edges
  double foot_length_m = 0.22;
  double foot_width_m = 0.11;
  double mass_kg = 30.5;
  double gravity_mps2 = 9.80665;
};

enum class SupportPhase : std::uint8_t {
  kDoubleSupport,  // standing, double support, toe-off: the integral runs
  kSingleSupport,  // integral frozen
  kHeelStrike,     // integral frozen
};

struct StabilizerInput {
  double dt_s = 0.002;
  double omega_radps = 4.2;                             // the planner's omega
  Eigen::Vector2d xi_ref_m = Eigen::Vector2d::Zero();   // planner reference
  Eigen::Vector2d cop_ref_m = Eigen::Vector2d::Zero();  // planner reference
  Eigen::Vector2d xi_m = Eigen::Vector2d::Zero();       // estimate
  SupportPhase phase = SupportPhase::kDoubleSupport;
  Pose2 left_sole{};
  Pose2 right_sole{};
  bool left_support = true;  // the foot carries load and counts in the support polygon
  bool right_support = true;
  double com_acc_z_mps2 = 0.0;  // vertical CoM acceleration (0 at constant height)
};

struct FootWrenchTarget {
  bool support = false;
  double share = 0.0;  // of the vertical force, in [0, 1]
  double fz_N = 0.0;
  Eigen::Vector2d cop_m = Eigen::Vector2d::Zero();       // world
  Eigen::Vector2d cop_sole_m = Eigen::Vector2d::Zero();  // in the sole frame
};

struct WrenchSplit {
  FootWrenchTarget left;
  FootWrenchTarget right;
  double residual_m = 0.0;  // |net CoP of the split - zmp|
};

struct StabilizerOutput {
  Eigen::Vector2d zmp_m = Eigen::Vector2d::Zero();            // desired, inside the polygon
  Eigen::Vector2d zmp_unclamped_m = Eigen::Vector2d::Zero();  // what the PI law asked for
  bool saturated = false;
  Eigen::Vector2d dcm_error_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d integral_m_s = Eigen::Vector2d::Zero();
  bool integrating = false;
  WrenchSplit feet{};
};

// Splits `zmp` (assumed in the hull of the two soles; it is not clamped here) between the soles.
WrenchSplit distribute(const Eigen::Vector2d& zmp, const Pose2& left_sole,
                       const ConvexPolygon& left, const Pose2& right_sole,
                       const ConvexPolygon& right, double fz_total_N);

class DcmStabilizer {
 public:
  explicit DcmStabilizer(const DcmStabilizerParams& params = {});

  const DcmStabilizerParams& params() const { return params_; }

  StabilizerOutput update(const StabilizerInput& in);

  void reset() { integral_.setZero(); }
  const Eigen::Vector2d& integral() const { return integral_; }

  // The support polygon for the given feet (soles shrunk by the margin).
  ConvexPolygon support_polygon(const StabilizerInput& in) const;

 private:
  DcmStabilizerParams params_;
  Eigen::Vector2d integral_ = Eigen::Vector2d::Zero();
};

}  // namespace stride::control
