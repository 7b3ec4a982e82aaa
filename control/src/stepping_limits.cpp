#include "stride/control/stepping_limits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace stride::control {
namespace {

bool finite(const Pose2& p) {
  return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.yaw_rad);
}

// Limits are compared with this slack (1 nm, 1 nrad, 1 ns): a projected step lands on a limit up
// to the rounding of compose/relative, and must then pass.
constexpr double kSlack = 1e-9;

Feasibility reject(StepRejection reason, double value, double limit) {
  return {false, reason, value, limit};
}

std::size_t finish(int n, std::span<char> out) {
  if (n < 0 || out.empty()) return 0;
  return std::min(static_cast<std::size_t>(n), out.size() - 1);
}

}  // namespace

const char* validate(const SteppingLimitsParams& p) {
  const double values[] = {p.max_forward_m,        p.max_backward_m,       p.max_width_m,
                           p.min_width_m,          p.max_turn_outward_rad, p.max_turn_inward_rad,
                           p.foot_length_m,        p.foot_width_m,         p.collision_margin_m,
                           p.min_double_support_s, p.min_single_support_s};
  for (double v : values) {
    if (!std::isfinite(v) || v < 0.0) return "stepping limits must be finite and non-negative";
  }
  if (p.max_width_m <= p.min_width_m) return "max_width_m must exceed min_width_m";
  if (p.foot_length_m <= 0.0 || p.foot_width_m <= 0.0) return "foot size must be positive";
  // Parallel feet at the minimum width must not collide: otherwise no step at min width is
  // feasible and project_to_feasible could not always succeed.
  if (p.min_width_m < p.foot_width_m + p.collision_margin_m) {
    return "min_width_m must be at least foot_width_m + collision_margin_m";
  }
  return "";
}

const char* to_string(StepRejection reason) {
  switch (reason) {
    case StepRejection::kNone:
      return "feasible";
    case StepRejection::kNotFinite:
      return "not finite";
    case StepRejection::kSameSide:
      return "steps with the stance foot";
    case StepRejection::kBadTiming:
      return "phase too short";
    case StepRejection::kTooFarForward:
      return "too far forward";
    case StepRejection::kTooFarBackward:
      return "too far backward";
    case StepRejection::kTooWide:
      return "too wide";
    case StepRejection::kTooNarrow:
      return "too narrow (feet cross)";
    case StepRejection::kTurnOutward:
      return "turns too far outward";
    case StepRejection::kTurnInward:
      return "turns too far inward";
    case StepRejection::kFootCollision:
      return "feet collide";
  }
  return "unknown";
}

const char* unit_of(StepRejection reason) {
  switch (reason) {
    case StepRejection::kTooFarForward:
    case StepRejection::kTooFarBackward:
    case StepRejection::kTooWide:
    case StepRejection::kTooNarrow:
    case StepRejection::kFootCollision:
      return "m";
    case StepRejection::kTurnOutward:
    case StepRejection::kTurnInward:
      return "rad";
    case StepRejection::kBadTiming:
      return "s";
    default:
      return "";
  }
}

std::size_t Feasibility::format(std::span<char> out) const {
  if (out.empty()) return 0;
  if (ok || *unit_of(reason) == '\0') {
    return finish(std::snprintf(out.data(), out.size(), "%s", text()), out);
  }
  return finish(std::snprintf(out.data(), out.size(), "%s: %.3f %s, limit %.3f %s", text(), value,
                              unit_of(reason), limit, unit_of(reason)),
                out);
}

std::size_t PlanFeasibility::format(std::span<char> out) const {
  if (out.empty()) return 0;
  if (ok) return finish(std::snprintf(out.data(), out.size(), "plan feasible"), out);
  const int n = std::snprintf(out.data(), out.size(), "step %zu: ", index);
  const std::size_t head = finish(n, out);
  return head + step.format(out.subspan(head));
}

SteppingLimits::SteppingLimits(const SteppingLimitsParams& params)
    : params_(params), valid_(*validate(params) == '\0') {}

StepGeometry SteppingLimits::geometry(const Footstep& stance, const Footstep& step) const {
  const Pose2 rel = relative(stance.world_T_sole, step.world_T_sole);
  const double s = outward_sign(step.side);
  return {rel.x_m, s * rel.y_m, s * rel.yaw_rad};
}

ConvexPolygon SteppingLimits::foot_polygon(const Pose2& world_T_sole) const {
  return ConvexPolygon::rectangle(world_T_sole, params_.foot_length_m, params_.foot_width_m);
}

double SteppingLimits::foot_gap_m(const Pose2& a, const Pose2& b) const {
  return ConvexPolygon::separation(foot_polygon(a), foot_polygon(b));
}

Feasibility SteppingLimits::check(const Footstep& stance, const Footstep& step) const {
  const SteppingLimitsParams& p = params_;
  if (!valid_ || !finite(stance.world_T_sole) || !finite(step.world_T_sole)) {
    return reject(StepRejection::kNotFinite, 0.0, 0.0);
  }
  if (stance.side == step.side) return reject(StepRejection::kSameSide, 0.0, 0.0);
  if (step.timing) {
    const StepTiming& t = *step.timing;
    if (!std::isfinite(t.double_support_s) || !std::isfinite(t.single_support_s)) {
      return reject(StepRejection::kNotFinite, 0.0, 0.0);
    }
    if (t.double_support_s < p.min_double_support_s - kSlack) {
      return reject(StepRejection::kBadTiming, t.double_support_s, p.min_double_support_s);
    }
    if (t.single_support_s < p.min_single_support_s - kSlack) {
      return reject(StepRejection::kBadTiming, t.single_support_s, p.min_single_support_s);
    }
  }
  const StepGeometry g = geometry(stance, step);
  if (g.forward_m > p.max_forward_m + kSlack) {
    return reject(StepRejection::kTooFarForward, g.forward_m, p.max_forward_m);
  }
  if (-g.forward_m > p.max_backward_m + kSlack) {
    return reject(StepRejection::kTooFarBackward, -g.forward_m, p.max_backward_m);
  }
  if (g.width_m > p.max_width_m + kSlack)
    return reject(StepRejection::kTooWide, g.width_m, p.max_width_m);
  if (g.width_m < p.min_width_m - kSlack) {
    return reject(StepRejection::kTooNarrow, g.width_m, p.min_width_m);
  }
  if (g.turn_outward_rad > p.max_turn_outward_rad + kSlack) {
    return reject(StepRejection::kTurnOutward, g.turn_outward_rad, p.max_turn_outward_rad);
  }
  if (-g.turn_outward_rad > p.max_turn_inward_rad + kSlack) {
    return reject(StepRejection::kTurnInward, -g.turn_outward_rad, p.max_turn_inward_rad);
  }
  const double gap = foot_gap_m(stance.world_T_sole, step.world_T_sole);
  if (gap < p.collision_margin_m - kSlack) {
    return reject(StepRejection::kFootCollision, gap, p.collision_margin_m);
  }
  return {};
}

PlanFeasibility SteppingLimits::check_plan(const StanceFeet& start,
                                           std::span<const Footstep> steps) const {
  StanceFeet feet = start;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const Side stance_side = opposite(steps[i].side);
    const Footstep stance{stance_side, feet.of(stance_side), {}};
    const Feasibility f = check(stance, steps[i]);
    if (!f.ok) return {false, i, f};
    feet.of(steps[i].side) = steps[i].world_T_sole;
  }
  return {};
}

Footstep SteppingLimits::from_geometry(const Footstep& stance, const Footstep& step,
                                       double forward_m, double width_m,
                                       double turn_outward_rad) const {
  const double s = outward_sign(step.side);
  Footstep out = step;
  out.world_T_sole = compose(stance.world_T_sole, {forward_m, s * width_m, s * turn_outward_rad});
  return out;
}

Footstep SteppingLimits::project_to_feasible(const Footstep& stance_in,
                                             const Footstep& step) const {
  const SteppingLimitsParams& p = params_;
  Footstep stance = stance_in;
  stance.side = opposite(step.side);
  if (!valid_ || !finite(stance.world_T_sole)) return step;
  Footstep candidate = step;
  if (!finite(candidate.world_T_sole)) {
    // Nothing sensible to stay near: the nominal side-by-side stance is the nearest safe step.
    candidate.world_T_sole =
        compose(stance.world_T_sole, {0.0, outward_sign(step.side) * p.min_width_m, 0.0});
  }
  if (candidate.timing) {
    StepTiming& t = *candidate.timing;
    if (!std::isfinite(t.double_support_s)) t.double_support_s = p.min_double_support_s;
    if (!std::isfinite(t.single_support_s)) t.single_support_s = p.min_single_support_s;
    t.double_support_s = std::max(t.double_support_s, p.min_double_support_s);
    t.single_support_s = std::max(t.single_support_s, p.min_single_support_s);
  }
  if (check(stance, candidate).ok) return candidate;

  const StepGeometry g = geometry(stance, candidate);
  const double forward = std::clamp(g.forward_m, -p.max_backward_m, p.max_forward_m);
  double width = std::clamp(g.width_m, p.min_width_m, p.max_width_m);
  double turn = std::clamp(g.turn_outward_rad, -p.max_turn_inward_rad, p.max_turn_outward_rad);
  Footstep out = from_geometry(stance, candidate, forward, width, turn);
  auto clear = [&](const Footstep& f) {
    return foot_gap_m(stance.world_T_sole, f.world_T_sole) >= p.collision_margin_m;
  };
  if (clear(out)) return out;

  // Move outward: the smallest width that clears the rectangles. The gap is not monotonic in
  // general, so bracket it by a coarse scan, then bisect inside the bracket.
  constexpr double kScanStep_m = 0.005;
  double lo = width;
  double hi = width;
  bool found = false;
  while (hi < p.max_width_m) {
    lo = hi;
    hi = std::min(hi + kScanStep_m, p.max_width_m);
    if (clear(from_geometry(stance, candidate, forward, hi, turn))) {
      found = true;
      break;
    }
  }
  if (found) {
    for (int i = 0; i < 30; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (clear(from_geometry(stance, candidate, forward, mid, turn))) {
        hi = mid;
      } else {
        lo = mid;
      }
    }
    return from_geometry(stance, candidate, forward, hi, turn);
  }
  // Even the widest step collides at this turn: drop the turn (parallel feet at min width are
  // clear by validate()).
  turn = 0.0;
  width = std::clamp(g.width_m, p.min_width_m, p.max_width_m);
  return from_geometry(stance, candidate, forward, width, turn);
}

}  // namespace stride::control
