#include "stride/control/stepping_strategy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace stride::control {
namespace {

constexpr int kDescentCells = 30;  // grid cells over [0, beta] for the first step's descent
constexpr int kRefineIterations = 30;
constexpr double kProbe_rad = 1e-6;
constexpr double kStationary_m = 1e-12;

// The unit vector at angle theta from the outward lateral axis of a foot of `side` standing at
// `stance` (theta > 0: forward), in the world.
Eigen::Vector2d sector_direction(const Pose2& stance, Side swing_side, double theta) {
  const Eigen::Vector2d local(std::sin(theta), outward_sign(swing_side) * std::cos(theta));
  const double c = std::cos(stance.yaw_rad), s = std::sin(stance.yaw_rad);
  return {c * local.x() - s * local.y(), s * local.x() + c * local.y()};
}

// The sector angle nearest the direction from the stance foot to q.
double nearest_angle(const Pose2& stance, Side swing_side, const Eigen::Vector2d& q,
                     double beta_rad) {
  const Eigen::Vector2d local = inverse_transform_point(stance, q);
  if (local.norm() < 1e-12) return 0.0;
  const double theta = std::atan2(local.x(), outward_sign(swing_side) * local.y());
  // Straight across the stance foot the lateral step is stationary (see descend_from_lateral).
  if (std::abs(theta) > std::numbers::pi - 1e-12) return 0.0;
  return std::clamp(theta, -beta_rad, beta_rad);
}

Pose2 landing(const Pose2& stance, Side swing_side, double radius_m, double theta) {
  const Eigen::Vector2d p =
      translation(stance) + radius_m * sector_direction(stance, swing_side, theta);
  return {p.x(), p.y(), stance.yaw_rad};
}

// Passes a step through the stepping limits (when given); true when it had to move.
bool make_feasible(const SteppingLimits* limits, const Pose2& stance, Side swing_side,
                   Footstep* step) {
  if (limits == nullptr) return false;
  const Footstep stance_step{opposite(swing_side), stance, {}};
  if (limits->check(stance_step, *step).ok) return false;
  *step = limits->project_to_feasible(stance_step, *step);
  return true;
}

StepTiming timing_of(double duration_s, double ds_fraction) {
  return {ds_fraction * duration_s, (1.0 - ds_fraction) * duration_s};
}

Eigen::Vector2d mid(const Pose2& a, const Pose2& b) {
  return 0.5 * (translation(a) + translation(b));
}

// Two steps with the first at angle theta1: the second in closed form. Without projection.
double two_step_distance(const StanceFeet& feet, Side first, const Eigen::Vector2d& p,
                         double theta1, const SteppingStrategyParams& prm) {
  const Side second = opposite(first);
  const Pose2 a = landing(feet.of(second), first, prm.l_min_m, theta1);
  const double theta2 = nearest_angle(a, second, p, prm.beta_rad);
  const Pose2 b = landing(a, second, prm.l_max_m, theta2);
  return (mid(a, b) - p).norm();
}

// The local minimum of f on [-beta, beta] reached by descending from the lateral step (angle 0),
// as the paper's gradient descent from the lateral configuration does: grid steps downhill on the
// side that improves, then a golden-section search in the last two cells. Where 0 is stationary
// (P exactly on the lateral axis) the lateral step is kept.
template <typename F>
double descend_from_lateral(const F& f, double beta_rad) {
  const double h = beta_rad / kDescentCells;
  const double f0 = f(0.0), fp = f(kProbe_rad), fm = f(-kProbe_rad);
  if (!(std::min(fp, fm) < f0 - kStationary_m)) return 0.0;
  const double sgn = fp < fm ? 1.0 : -1.0;
  int k = 0;
  double fk = f0;
  while (k < kDescentCells) {
    const double next = f(sgn * (k + 1) * h);
    if (next >= fk) break;
    fk = next;
    ++k;
  }
  double lo = sgn * std::max(k - 1, 0) * h, hi = sgn * std::min(k + 1, kDescentCells) * h;
  if (lo > hi) std::swap(lo, hi);
  constexpr double kG = 0.6180339887498949;
  for (int it = 0; it < kRefineIterations; ++it) {
    const double m1 = hi - kG * (hi - lo), m2 = lo + kG * (hi - lo);
    if (f(m1) < f(m2)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  const double t = 0.5 * (lo + hi);
  return f(t) <= fk ? t : sgn * k * h;
}
}  // namespace

const char* validate(const SteppingStrategyParams& p) {
  if (!(std::isfinite(p.beta_rad) && p.beta_rad > 0.0 && p.beta_rad < 0.5 * std::numbers::pi)) {
    return "stepping_strategy.beta_rad must be in (0, pi/2)";
  }
  if (!(std::isfinite(p.l_min_m) && p.l_min_m > 0.0))
    return "stepping_strategy.l_min_m must be > 0";
  if (!(std::isfinite(p.l_max_m) && p.l_max_m > p.l_min_m)) {
    return "stepping_strategy.l_max_m must be > l_min_m";
  }
  if (!(std::isfinite(p.lambda) && p.lambda > 0.0)) return "stepping_strategy.lambda must be > 0";
  if (!(std::isfinite(p.delta_m) && p.delta_m >= 0.0)) {
    return "stepping_strategy.delta_m must be >= 0";
  }
  if (!(std::isfinite(p.single_step_s) && p.single_step_s > 0.0) ||
      !(std::isfinite(p.two_step_s) && p.two_step_s > 0.0)) {
    return "stepping_strategy durations must be > 0";
  }
  if (!(std::isfinite(p.double_support_fraction) && p.double_support_fraction > 0.0 &&
        p.double_support_fraction < 1.0)) {
    return "stepping_strategy.double_support_fraction must be in (0, 1)";
  }
  return "";
}

const char* to_string(SteppingAction a) {
  switch (a) {
    case SteppingAction::kLeft:
      return "c1 (left step)";
    case SteppingAction::kRight:
      return "c2 (right step)";
    case SteppingAction::kLeftRight:
      return "c3 (left then right)";
    case SteppingAction::kRightLeft:
      return "c4 (right then left)";
  }
  return "?";
}

Eigen::Vector2d target_point(const StanceFeet& feet, const Eigen::Vector2d& d_m,
                             const SteppingStrategyParams& params) {
  return mid(feet.left, feet.right) + params.lambda * d_m;
}

SteppingCandidate best_steps(SteppingAction action, const StanceFeet& feet,
                             const Eigen::Vector2d& p, const SteppingLimits* limits,
                             const SteppingStrategyParams& prm) {
  SteppingCandidate c;
  const bool single = step_count(action) == 1;
  const Side first = action == SteppingAction::kLeft || action == SteppingAction::kLeftRight
                         ? Side::kLeft
                         : Side::kRight;
  const Side second = opposite(first);
  const Pose2& stance = feet.of(second);
  if (single) {
    // The CoM target runs on the arc of radius l_max / 2 about the stance foot.
    const double theta = descend_from_lateral(
        [&](double th) {
          return (mid(stance, landing(stance, first, prm.l_max_m, th)) - p).norm();
        },
        prm.beta_rad);
    Footstep s{first, landing(stance, first, prm.l_max_m, theta),
               timing_of(prm.single_step_s, prm.double_support_fraction)};
    c.projected = make_feasible(limits, stance, first, &s);
    c.steps[0] = s;
    c.com_target_m = mid(stance, s.world_T_sole);
  } else {
    // The first angle descends from the lateral step; the second is in closed form for it.
    const double theta1 = descend_from_lateral(
        [&](double th) { return two_step_distance(feet, first, p, th, prm); }, prm.beta_rad);
    const StepTiming t = timing_of(0.5 * prm.two_step_s, prm.double_support_fraction);
    Footstep s1{first, landing(stance, first, prm.l_min_m, theta1), t};
    c.projected = make_feasible(limits, stance, first, &s1);
    const double theta2 = nearest_angle(s1.world_T_sole, second, p, prm.beta_rad);
    Footstep s2{second, landing(s1.world_T_sole, second, prm.l_max_m, theta2), t};
    c.projected = make_feasible(limits, s1.world_T_sole, second, &s2) || c.projected;
    c.steps[0] = s1;
    c.steps[1] = s2;
    c.com_target_m = mid(s1.world_T_sole, s2.world_T_sole);
  }
  c.distance_m = (c.com_target_m - p).norm();
  return c;
}

SteppingDecision decide_steps_toward(const StanceFeet& feet, const Eigen::Vector2d& p,
                                     const SteppingLimits* limits,
                                     const SteppingStrategyParams& prm) {
  SteppingDecision d;
  d.p_m = p;
  for (int a = 0; a < 4; ++a) {
    d.candidates[a] = best_steps(static_cast<SteppingAction>(a), feet, p, limits, prm);
  }
  const auto dist = [&](SteppingAction a) { return d.candidates[static_cast<int>(a)].distance_m; };
  const SteppingAction one = dist(SteppingAction::kLeft) <= dist(SteppingAction::kRight)
                                 ? SteppingAction::kLeft
                                 : SteppingAction::kRight;
  const SteppingAction two = dist(SteppingAction::kLeftRight) <= dist(SteppingAction::kRightLeft)
                                 ? SteppingAction::kLeftRight
                                 : SteppingAction::kRightLeft;
  // Two steps only when they improve on one by at least delta.
  d.action = prm.two_steps_enabled && dist(two) + prm.delta_m < dist(one) ? two : one;
  d.duration_s = step_count(d.action) == 1 ? prm.single_step_s : prm.two_step_s;
  return d;
}

SteppingDecision decide_steps(const StanceFeet& feet, const Eigen::Vector2d& d_m,
                              const SteppingLimits* limits, const SteppingStrategyParams& prm) {
  return decide_steps_toward(feet, target_point(feet, d_m, prm), limits, prm);
}

}  // namespace stride::control
