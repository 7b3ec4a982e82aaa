// CoP admittance for a position-controlled robot: the measured CoP of each foot is made to follow
// the desired one by rotating the foot (ankle roll/pitch offsets), and the net ZMP error moves the
// CoM reference (the COMAN stabilizer's Delta_com).
//
// Foot damping control (Kajita et al., "Biped walking stabilization based on linear inverted
// pendulum tracking", IROS 2010): per foot and axis,
//   d theta / dt = (tau_meas - tau_des) / D - theta / T_leak
// where tau is the ground-reaction torque about the ankle in the sole frame from a vertical force
// fz at CoP (x, y): tau_roll = y fz, tau_pitch = -x fz (the ankle is straight above the sole
// centre). theta is a rotation of the sole about its own x (roll) / y (pitch) axis, right-hand
// rule: the foot yields in the direction of the excess torque, which lifts the over-loaded edge
// and moves the CoP back toward the desired one. (Written with tau_des - tau_meas when theta is
// taken as the opposite rotation; the sign here is fixed by the test of the physical direction.)
// On stride_biped the ankle pitch (y) and roll (x) axes meet at the ankle centre above the sole
// centre, so theta adds directly to the ankle pitch and roll joints of the nominal pose.
// The leak returns theta to zero when the error is gone (the foot re-levels).
//
// CoM admittance ("Compliant attitude control and stepping strategy for balance recovery with the
// humanoid COMAN", Sec. III and its stabilizer ref. [19]): the CoP deviation becomes a horizontal
// offset of the CoM reference,
//   d Delta_com / dt = K_com (zmp_meas - zmp_des) - Delta_com / T_com,
// which yields in the direction of a push (the disturbance vector of Sec. III is
// d = Delta_com + K d(Delta_com)/dt with K = 0.13 s, step when |d| > 0.01 m). Delta_com and its
// rate are exposed for it.
//
// Both first-order laws are integrated exactly for a constant input over the cycle
// (x <- x e^{-dt/T} + T (1 - e^{-dt/T}) u) so the result does not depend on the cycle rate, and
// clamped.
//
// Real-time contract: allocation free.
#pragma once

#include <Eigen/Core>

namespace stride::control {

struct CopAdmittanceParams {
  double roll_damping_Nms_per_rad = 100.0;  // D: larger is stiffer (slower yielding)
  double pitch_damping_Nms_per_rad = 100.0;
  double ankle_leak_time_s = 1.0;
  double max_ankle_offset_rad = 0.15;
  double min_loaded_force_N = 30.0;  // a foot carrying less is not controlled (offsets leak)
  double com_gain_per_s = 1.0;       // K_com
  double com_leak_time_s = 1.0;      // T_com
  double max_com_offset_m = 0.05;
};

struct FootCop {
  Eigen::Vector2d cop_sole_m = Eigen::Vector2d::Zero();  // in the sole frame
  double fz_N = 0.0;
};

struct CopAdmittanceInput {
  double dt_s = 0.002;
  FootCop left_desired{}, right_desired{};    // from the stabilizer's split
  FootCop left_measured{}, right_measured{};  // from the foot F/T sensors
  bool left_contact = true, right_contact = true;
  Eigen::Vector2d zmp_desired_m = Eigen::Vector2d::Zero();   // net, world
  Eigen::Vector2d zmp_measured_m = Eigen::Vector2d::Zero();  // net, world
  bool zmp_valid = true;  // false e.g. with no foot loaded: the CoM offset only leaks
};

struct AnkleOffsets {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double roll_rate_radps = 0.0;
  double pitch_rate_radps = 0.0;
};

struct CopAdmittanceOutput {
  AnkleOffsets left{}, right{};
  Eigen::Vector2d com_offset_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_offset_rate_mps = Eigen::Vector2d::Zero();
};

class CopAdmittance {
 public:
  explicit CopAdmittance(const CopAdmittanceParams& params = {});

  const CopAdmittanceParams& params() const { return params_; }

  CopAdmittanceOutput update(const CopAdmittanceInput& in);
  void reset();

  const Eigen::Vector2d& com_offset_m() const { return out_.com_offset_m; }
  const Eigen::Vector2d& com_offset_rate_mps() const { return out_.com_offset_rate_mps; }
  const CopAdmittanceOutput& last() const { return out_; }

 private:
  CopAdmittanceParams params_;
  CopAdmittanceOutput out_{};
};

}  // namespace stride::control
