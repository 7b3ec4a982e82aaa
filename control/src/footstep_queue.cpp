#include "stride/control/footstep_queue.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace stride::control {
namespace {

// Feet closer than this to the requested pose count as there (far below any tolerance a test or
// the robot cares about, far above rounding in compose()).
constexpr double kAtPose = 1e-9;

// Steps needed to cover `amount` with at most `per_step` each (0 for no motion).
std::size_t steps_for(double amount, double per_step) {
  if (std::abs(amount) <= 1e-12) return 0;
  if (per_step <= 0.0) return FootstepQueue::kCapacity + 1;  // cannot move: too many steps
  const double n = std::ceil(std::abs(amount) / per_step - 1e-9);
  return n > static_cast<double>(FootstepQueue::kCapacity) ? FootstepQueue::kCapacity + 1
                                                           : static_cast<std::size_t>(n);
}

bool finite(const Pose2& p) {
  return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.yaw_rad);
}

QueueResult status(QueueStatus s, std::size_t steps) { return {s, 0, {}, steps}; }

}  // namespace

const char* to_string(QueueStatus s) {
  switch (s) {
    case QueueStatus::kOk:
      return "ok";
    case QueueStatus::kInfeasibleStep:
      return "infeasible step";
    case QueueStatus::kTooManySteps:
      return "too many steps for the queue";
    case QueueStatus::kBadCommand:
      return "bad command";
    case QueueStatus::kGoalNotReached:
      return "goal not reached by the closing steps";
    case QueueStatus::kFootSwinging:
      return "the first step is for the foot swinging now: start with the other foot";
  }
  return "unknown";
}

std::size_t QueueResult::format(std::span<char> out) const {
  if (out.empty()) return 0;
  if (status == QueueStatus::kInfeasibleStep) {
    return PlanFeasibility{false, index, step}.format(out);
  }
  const int n = std::snprintf(out.data(), out.size(), "%s", to_string(status));
  return n < 0 ? 0 : std::min(static_cast<std::size_t>(n), out.size() - 1);
}

FootstepQueue::FootstepQueue(const SteppingLimits& limits, const GaitParams& gait,
                             const StanceFeet& start)
    : limits_(limits), gait_(gait), start_(start) {}

StanceFeet FootstepQueue::feet_before(std::size_t i) const {
  StanceFeet feet = start_;
  for (std::size_t k = 0; k < std::min(i, size_); ++k)
    feet.of(steps_[k].side) = steps_[k].world_T_sole;
  return feet;
}

StanceFeet FootstepQueue::final_feet() const { return feet_before(size_); }

StepTiming FootstepQueue::timing(std::size_t i) const {
  return (i < size_ && steps_[i].timing) ? *steps_[i].timing : gait_.default_timing;
}

bool FootstepQueue::push_scratch(const Footstep& step) {
  if (scratch_size_ >= kCapacity) {
    scratch_overflow_ = true;
    return false;
  }
  scratch_[scratch_size_++] = step;
  return true;
}

QueueResult FootstepQueue::commit_scratch(std::size_t keep) {
  if (scratch_overflow_ || keep + scratch_size_ > kCapacity) {
    return status(QueueStatus::kTooManySteps, size_);
  }
  const PlanFeasibility pf = limits_.check_plan(
      feet_before(keep), std::span<const Footstep>(scratch_.data(), scratch_size_));
  if (!pf.ok) return {QueueStatus::kInfeasibleStep, keep + pf.index, pf.step, size_};
  std::copy_n(scratch_.begin(), scratch_size_, steps_.begin() + static_cast<std::ptrdiff_t>(keep));
  size_ = keep + scratch_size_;
  return status(QueueStatus::kOk, size_);
}

QueueResult FootstepQueue::replace(std::span<const Footstep> steps, std::size_t keep) {
  if (keep > size_) return status(QueueStatus::kBadCommand, size_);
  if (keep + steps.size() > kCapacity) return status(QueueStatus::kTooManySteps, size_);
  scratch_size_ = 0;
  scratch_overflow_ = false;
  for (const Footstep& s : steps) push_scratch(s);
  return commit_scratch(keep);
}

QueueResult FootstepQueue::append(std::span<const Footstep> steps) { return replace(steps, size_); }

bool FootstepQueue::push_toward(StanceFeet* feet, Side side, const Pose2& target) {
  const Footstep stance{opposite(side), feet->of(opposite(side)), {}};
  const Footstep step = limits_.project_to_feasible(stance, Footstep{side, target, {}});
  feet->of(side) = step.world_T_sole;
  return push_scratch(step);
}

QueueResult FootstepQueue::close_at(StanceFeet* feet, Side last, const Pose2& world_T_mid) {
  const StanceFeet goal = feet_side_by_side(world_T_mid, gait_.nominal_width_m);
  auto at_goal = [&](Side s) { return pose_distance(feet->of(s), goal.of(s)) <= kAtPose; };
  for (std::size_t i = 0; i < gait_.max_closing_steps; ++i) {
    if (at_goal(Side::kLeft) && at_goal(Side::kRight)) break;
    // Alternate; but never spend a step on a foot that is already in place.
    Side side = opposite(last);
    if (at_goal(side)) side = last;
    if (!push_toward(feet, side, goal.of(side))) return status(QueueStatus::kTooManySteps, size_);
    last = side;
  }
  if (!(at_goal(Side::kLeft) && at_goal(Side::kRight))) {
    return status(QueueStatus::kGoalNotReached, size_);
  }
  return status(QueueStatus::kOk, size_);
}

QueueResult FootstepQueue::plan_velocity(const VelocityCommand& c, std::size_t keep,
                                         std::optional<Side> lead) {
  if (keep > size_ || !std::isfinite(c.vx_mps) || !std::isfinite(c.vy_mps) ||
      !std::isfinite(c.wz_radps) || !std::isfinite(c.duration_s) || c.duration_s < 0.0) {
    return status(QueueStatus::kBadCommand, size_);
  }
  const SteppingLimitsParams& lim = limits_.params();
  const double f = gait_.planning_fraction;
  const double w = gait_.nominal_width_m;
  const double period =
      gait_.default_timing.double_support_s + gait_.default_timing.single_support_s;
  if (!(period > 0.0)) return status(QueueStatus::kBadCommand, size_);

  // Per-step motion of the frame between the feet, clamped to what one step can do. In steady
  // walking each step moves the swing foot relative to the stance foot by this much forward,
  // by w +- dy across and by dyaw in turn (inward for every other step): hence the bounds.
  const double max_lateral = f * std::min(lim.max_width_m - w, w - lim.min_width_m);
  const double max_turn = f * std::min(lim.max_turn_outward_rad, lim.max_turn_inward_rad);
  const Pose2 d{std::clamp(c.vx_mps * period, -f * lim.max_backward_m, f * lim.max_forward_m),
                std::clamp(c.vy_mps * period, -max_lateral, max_lateral),
                std::clamp(c.wz_radps * period, -max_turn, max_turn)};
  const bool moves =
      std::abs(d.x_m) > 1e-12 || std::abs(d.y_m) > 1e-12 || std::abs(d.yaw_rad) > 1e-12;
  const double n_real = std::ceil(c.duration_s / period - 1e-9);
  if (moves && n_real > static_cast<double>(kCapacity))
    return status(QueueStatus::kTooManySteps, size_);
  const std::size_t n = moves ? static_cast<std::size_t>(n_real) : 0;

  // Lead with the foot on the side the robot moves or turns to: its step opens, the other closes.
  Side side = Side::kLeft;
  if (std::abs(d.y_m) > 1e-9) {
    side = d.y_m > 0.0 ? Side::kLeft : Side::kRight;
  } else if (std::abs(d.yaw_rad) > 1e-9) {
    side = d.yaw_rad > 0.0 ? Side::kLeft : Side::kRight;
  }
  if (lead) side = *lead;

  scratch_size_ = 0;
  scratch_overflow_ = false;
  StanceFeet feet = feet_before(keep);
  Pose2 base = midpoint(feet);
  Side last = opposite(side);
  for (std::size_t k = 0; k < n; ++k) {
    base = compose(base, d);
    if (!push_toward(&feet, side, compose(base, {0.0, outward_sign(side) * 0.5 * w, 0.0}))) break;
    last = side;
    side = opposite(side);
  }
  // Stop with the feet side by side, next to the foot that stepped last.
  const Pose2 stop =
      n > 0 ? compose(feet.of(last), {0.0, -outward_sign(last) * 0.5 * w, 0.0}) : midpoint(feet);
  const QueueResult closed = close_at(&feet, last, stop);
  if (!closed.ok()) return closed;
  return commit_scratch(keep);
}

QueueResult FootstepQueue::plan_goal(const Pose2& goal, GoalPath path, std::size_t keep,
                                     std::optional<Side> lead) {
  if (keep > size_ || !finite(goal)) return status(QueueStatus::kBadCommand, size_);
  const SteppingLimitsParams& lim = limits_.params();
  const double f = gait_.planning_fraction;
  const double w = gait_.nominal_width_m;
  const double max_forward = f * lim.max_forward_m;
  const double max_backward = f * lim.max_backward_m;
  const double max_lateral = f * std::min(lim.max_width_m - w, w - lim.min_width_m);
  const double max_turn = f * std::min(lim.max_turn_outward_rad, lim.max_turn_inward_rad);

  scratch_size_ = 0;
  scratch_overflow_ = false;
  StanceFeet feet = feet_before(keep);
  const Pose2 start = midpoint(feet);
  const Pose2 rel = relative(start, goal);
  const double distance = std::hypot(rel.x_m, rel.y_m);
  if (distance < gait_.direct_below_m) path = GoalPath::kDirect;

  Side side = Side::kLeft;
  Side last = Side::kRight;
  auto step_at = [&](const Pose2& base) {
    const bool pushed =
        push_toward(&feet, side, compose(base, {0.0, outward_sign(side) * 0.5 * w, 0.0}));
    last = side;
    side = opposite(side);
    return pushed;
  };

  if (path == GoalPath::kTurnWalkTurn) {
    const double heading = std::atan2(goal.y_m - start.y_m, goal.x_m - start.x_m);
    const double turn1 = wrap_angle(heading - start.yaw_rad);
    const double turn2 = wrap_angle(goal.yaw_rad - heading);
    const std::size_t n1 = steps_for(turn1, max_turn);
    const std::size_t n2 = steps_for(distance, max_forward);
    const std::size_t n3 = steps_for(turn2, max_turn);
    if (n1 + n2 + n3 > kCapacity) return status(QueueStatus::kTooManySteps, size_);
    // Turning left, the left foot opens first (an outward turn), and vice versa.
    side = lead.value_or(turn1 >= 0.0 ? Side::kLeft : Side::kRight);
    last = opposite(side);
    for (std::size_t k = 1; k <= n1; ++k) {
      step_at({start.x_m, start.y_m,
               start.yaw_rad + turn1 * static_cast<double>(k) / static_cast<double>(n1)});
    }
    const Pose2 facing{start.x_m, start.y_m, heading};
    for (std::size_t k = 1; k <= n2; ++k) {
      step_at(
          compose(facing, {distance * static_cast<double>(k) / static_cast<double>(n2), 0.0, 0.0}));
    }
    for (std::size_t k = 1; k <= n3; ++k) {
      step_at(
          {goal.x_m, goal.y_m, heading + turn2 * static_cast<double>(k) / static_cast<double>(n3)});
    }
  } else {
    const std::size_t nx = steps_for(rel.x_m, rel.x_m >= 0.0 ? max_forward : max_backward);
    const std::size_t ny = steps_for(rel.y_m, max_lateral);
    const std::size_t nt = steps_for(rel.yaw_rad, max_turn);
    const std::size_t n = std::max({nx, ny, nt});
    if (n > kCapacity) return status(QueueStatus::kTooManySteps, size_);
    if (std::abs(rel.y_m) > 1e-9) {
      side = rel.y_m > 0.0 ? Side::kLeft : Side::kRight;
    } else {
      side = rel.yaw_rad >= 0.0 ? Side::kLeft : Side::kRight;
    }
    if (lead) side = *lead;
    last = opposite(side);
    for (std::size_t k = 1; k <= n; ++k) {
      const double a = static_cast<double>(k) / static_cast<double>(n);
      const Eigen::Vector2d p = transform_point(start, {a * rel.x_m, a * rel.y_m});
      step_at({p.x(), p.y(), start.yaw_rad + a * rel.yaw_rad});
    }
  }
  if (scratch_overflow_) return status(QueueStatus::kTooManySteps, size_);
  const QueueResult closed = close_at(&feet, last, goal);
  if (!closed.ok()) return closed;
  return commit_scratch(keep);
}

bool FootstepQueue::pop(const Pose2* landed) {
  if (size_ == 0) return false;
  start_.of(steps_[0].side) = landed != nullptr ? *landed : steps_[0].world_T_sole;
  std::copy(steps_.begin() + 1, steps_.begin() + static_cast<std::ptrdiff_t>(size_),
            steps_.begin());
  --size_;
  return true;
}

QueueResult FootstepQueue::transform_pending(const Pose2& dx, std::size_t first) {
  if (first > size_ || !finite(dx)) return status(QueueStatus::kBadCommand, size_);
  scratch_size_ = 0;
  scratch_overflow_ = false;
  for (std::size_t i = first; i < size_; ++i) {
    Footstep s = steps_[i];
    s.world_T_sole = compose(dx, s.world_T_sole);
    push_scratch(s);
  }
  return commit_scratch(first);
}

QueueResult FootstepQueue::move_step(std::size_t i, const Pose2& world_T_sole) {
  if (i >= size_ || !finite(world_T_sole)) return status(QueueStatus::kBadCommand, size_);
  // Only two checks change: step i against its stance, and the first later step of the other
  // foot, which stands on step i. Steps of the same foot in between keep their stance.
  const StanceFeet before = feet_before(i);
  Footstep moved = steps_[i];
  moved.world_T_sole = world_T_sole;
  const Side stance_side = opposite(moved.side);
  Feasibility f = limits_.check(Footstep{stance_side, before.of(stance_side), {}}, moved);
  if (!f.ok) return {QueueStatus::kInfeasibleStep, i, f, size_};
  for (std::size_t j = i + 1; j < size_; ++j) {
    if (steps_[j].side == moved.side) continue;
    f = limits_.check(moved, steps_[j]);
    if (!f.ok) return {QueueStatus::kInfeasibleStep, j, f, size_};
    break;
  }
  steps_[i] = moved;
  return status(QueueStatus::kOk, size_);
}

QueueResult FootstepQueue::set_start(const StanceFeet& feet) {
  start_ = feet;
  const PlanFeasibility pf = limits_.check_plan(start_, steps());
  if (!pf.ok) return {QueueStatus::kInfeasibleStep, pf.index, pf.step, size_};
  return status(QueueStatus::kOk, size_);
}

}  // namespace stride::control
