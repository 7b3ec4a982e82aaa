// One or two recovery steps from standing, chosen from the disturbance vector.
//
// Moro et al., "Compliant attitude control and stepping strategy for balance recovery with the
// humanoid COMAN", Sec. IV, Fig. 2 and 3 (algorithm A2):
// - the swing foot lands in an annular sector around the stance foot: radius l_min..l_max,
//   within beta of the stance foot's outward lateral axis (beta = 42 deg, read here as the half
//   angle: COMAN then reaches l_max sin(beta) = 0.16 m forward, which matches its steps);
// - after a single step the foot centres are l_max apart; in a sequence of two, l_min after the
//   first step and l_max after the second;
// - the four actions: c1 one left step, c2 one right step, c3 two steps left first, c4 two steps
//   right first;
// - the target point P = x0 + lambda d (x0: centre of the support polygon, lambda = 300); each
//   action is given the steps whose CoM target (the centre of the new support polygon, i.e. the
//   midpoint of the final feet) is closest to P; two steps are taken only if they improve on the
//   best single step by at least delta (0.10 m), so the decision map changes topology at
//   delta = l_max - l_min (Fig. 3);
// - one step lasts 0.7 s, a sequence of two 1.0 s (each of its steps faster).
// The feet keep the stance foot's yaw. A single step lands on the arc's point nearest the
// direction of P (closed form). For two steps the second step is in closed form for a given
// first step, and the first step's angle descends from the lateral step (theta1 = 0), like the
// paper's gradient descent from the lateral configuration: for P exactly on the lateral axis
// the lateral step is stationary and kept, which is the paper's worked example (distances
// lambda d and lambda d - (l_max - l_min), hence the change at delta = l_max - l_min). Note the
// global optimum there is a diagonal first step, better by l_min (1 - cos beta) (0.036 m for
// COMAN) at the price of a CoM target moved forward or backward; off the axis the descent finds
// it, so for l_max - l_min <= delta < l_max - l_min cos beta two steps answer pushes near, but
// not on, the lateral axis ("never ... in response to purely lateral perturbations", Sec. IV). When
// `limits` is given every step is passed through the stepping limits (stepping_limits.hpp, the one
// owner of feasibility): a step they reject is replaced by their projection and the CoM target is
// that of the projected steps, so nothing outside the feasible region is ever proposed.
//
// Pure functions, allocation free.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <numbers>

#include "stride/control/footstep.hpp"
#include "stride/control/stepping_limits.hpp"

namespace stride::control {

struct SteppingStrategyParams {
  double beta_rad = 42.0 * std::numbers::pi / 180.0;  // half angle of the sector
  double l_min_m = 0.14;
  double l_max_m = 0.245;
  double lambda = 300.0;  // P = x0 + lambda d
  double delta_m = 0.10;  // penalty on two steps
  double single_step_s = 0.7;
  double two_step_s = 1.0;  // both steps of a sequence
  // Share of each step spent in double support (shifting the weight) before the swing.
  double double_support_fraction = 0.3;
  bool two_steps_enabled = true;  // false: only c1 / c2
};

const char* validate(const SteppingStrategyParams& params);

enum class SteppingAction : std::uint8_t {
  kLeft = 0,   // c1
  kRight,      // c2
  kLeftRight,  // c3: left first
  kRightLeft,  // c4: right first
};

const char* to_string(SteppingAction a);
constexpr int step_count(SteppingAction a) {
  return a == SteppingAction::kLeft || a == SteppingAction::kRight ? 1 : 2;
}

struct SteppingCandidate {
  std::array<Footstep, 2> steps{};  // step_count(action) of them, with their timing
  Eigen::Vector2d com_target_m = Eigen::Vector2d::Zero();
  double distance_m = 0.0;  // |com_target - P|
  bool projected = false;   // the stepping limits moved a step
};

struct SteppingDecision {
  SteppingAction action = SteppingAction::kLeft;
  std::array<SteppingCandidate, 4> candidates{};  // by SteppingAction
  Eigen::Vector2d p_m = Eigen::Vector2d::Zero();
  double duration_s = 0.0;

  const SteppingCandidate& chosen() const { return candidates[static_cast<int>(action)]; }
  int count() const { return step_count(action); }
};

// x0: the centre of the support polygon (midpoint of the sole centres).
Eigen::Vector2d target_point(const StanceFeet& feet, const Eigen::Vector2d& d_m,
                             const SteppingStrategyParams& params);

// The best steps of one action toward P. `limits` may be null: the sector alone.
SteppingCandidate best_steps(SteppingAction action, const StanceFeet& feet,
                             const Eigen::Vector2d& p_m, const SteppingLimits* limits,
                             const SteppingStrategyParams& params);

// All four actions toward P and the choice among them (the decision map of Fig. 3 is this
// choice over a grid of P).
SteppingDecision decide_steps_toward(const StanceFeet& feet, const Eigen::Vector2d& p_m,
                                     const SteppingLimits* limits,
                                     const SteppingStrategyParams& params);

// From the disturbance vector: P = x0 + lambda d, then decide_steps_toward.
SteppingDecision decide_steps(const StanceFeet& feet, const Eigen::Vector2d& d_m,
                              const SteppingLimits* limits, const SteppingStrategyParams& params);

}  // namespace stride::control
