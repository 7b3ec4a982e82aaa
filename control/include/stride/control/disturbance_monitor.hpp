// Disturbance estimation and the standing / stepping state machine of COMAN's balance recovery.
//
// Moro et al., "Compliant attitude control and stepping strategy for balance recovery with the
// humanoid COMAN", Sec. II and III (algorithm A1):
// - d = Delta_com + K d(Delta_com)/dt, K = 0.13 s, Delta_com the stabilizer's horizontal CoM
//   reference offset (here cop_admittance's com_offset_m and its rate, the COMAN admittance
//   law);
// - S1 (keep standing): a stepping action is required when |d| > d_max (0.01 m);
// - S2 (stepping): lasts the steps decided in advance, until t_end + t_wait (t_wait = 150 ms):
//   without t_wait the landing impacts alone would trigger new steps.
// S2 starts when the caller says it queued the steps (begin_stepping: a trigger that found no
// feasible step leaves the machine in S1, so it retries next cycle) and t_end is the later of
// the planned end and the moment the caller reports the steps done (a heel-strike timeout can
// make them last longer than planned).
// Measured on stride_biped (issue 7 report): cop_admittance measures the CoP error against the
// DCM stabilizer's desired ZMP, which itself moves to the edge of the feet against a push, so
// Delta_com grows slowly (a trigger ~0.27 s after the onset of a 0.35 N*s/kg push). Integrating
// the CoP deviation from the standing reference instead (COMAN's stabilizer has no DCM loop)
// triggered within ~25 ms but gave repeated steps and no larger limits; not shipped.
//
// Deterministic, allocation free, no clocks: time comes in the input.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace stride::control {

struct DisturbanceParams {
  bool enabled = false;
  double k_s = 0.13;       // K: weight of the rate of change of Delta_com
  double d_max_m = 0.01;   // |d| above this asks for a step
  double t_wait_s = 0.15;  // after the steps, before S1 may trigger again
};

const char* validate(const DisturbanceParams& params);

// d = Delta_com + K dDelta_com/dt (Sec. III).
Eigen::Vector2d disturbance_vector(const Eigen::Vector2d& delta_com_m,
                                   const Eigen::Vector2d& delta_com_rate_mps, double k_s);

enum class BalanceState : std::uint8_t {
  kStanding = 0,  // S1
  kStepping,      // S2: steps in progress
  kWaiting,       // S2: steps done, t_wait not over yet
};

const char* to_string(BalanceState s);

struct DisturbanceInput {
  double t_s = 0.0;
  Eigen::Vector2d delta_com_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d delta_com_rate_mps = Eigen::Vector2d::Zero();
  // S1 only judges while the robot stands (not walking a commanded plan, not in a fault).
  bool standing = true;
  bool steps_done = true;  // no recovery step left to take
};

struct DisturbanceOutput {
  BalanceState state = BalanceState::kStanding;
  Eigen::Vector2d d_m = Eigen::Vector2d::Zero();
  bool trigger = false;  // S1 and |d| > d_max: decide steps and call begin_stepping
};

class DisturbanceMonitor {
 public:
  explicit DisturbanceMonitor(const DisturbanceParams& params = {});

  const DisturbanceParams& params() const { return params_; }

  DisturbanceOutput update(const DisturbanceInput& in);
  // The steps decided on the trigger are queued; they are planned to end after duration_s.
  void begin_stepping(double t_s, double duration_s);
  void reset();

  BalanceState state() const { return state_; }
  std::uint64_t triggers() const { return triggers_; }

 private:
  DisturbanceParams params_;
  BalanceState state_ = BalanceState::kStanding;
  double planned_end_s_ = 0.0;
  double wait_end_s_ = 0.0;
  std::uint64_t triggers_ = 0;
};

}  // namespace stride::control
